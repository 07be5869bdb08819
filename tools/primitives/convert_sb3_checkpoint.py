"""One-time migration: a gait-library primitive's SB3 files (policy.zip, vecnormalize.pkl) into the
pickle-free training state of gaitstack-primitives (``training_state.py``), so that the packaged
library can hold only ONNX + primitive.json while fine-tunes and the ONNX/torch parity checks keep
the torch weights.

    uv run python tools/primitives/convert_sb3_checkpoint.py LIBRARY_FOLDER/aliengo-trot-gated \\
        results/primitives/train-aliengo-trot-gated/state

It unpickles, so run it only on files this project wrote (the library of commit a1cb40c); nothing a
user supplies goes through it.
"""

from __future__ import annotations

import argparse
import json
import tomllib
from pathlib import Path

from gaitstack_primitives.gait_library import find_primitive
from gaitstack_primitives.learning_curve_csv import read_learning_curve
from gaitstack_primitives.sb3_vec_env import LocomotionVecEnv
from gaitstack_primitives.torch_setup import import_torch
from gaitstack_primitives.train_job import PPOParams
from gaitstack_primitives.training_state import save_training_state


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("primitive", type=Path, help="library folder holding policy.zip and vecnormalize.pkl")
    parser.add_argument("state", type=Path, help="training-state folder to write")
    args = parser.parse_args()
    import_torch().set_num_threads(1)
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    prim = find_primitive(str(args.primitive))
    train = tomllib.loads((args.primitive / "train.toml").read_text())
    ppo = PPOParams.model_validate(train["task"]["params"].get("ppo", {}))
    env_params = prim.env_params(
        **{
            k: v
            for k, v in train["task"]["params"].get("env", {}).items()
            if k
            in (
                "rewards",
                "commands",
                "episode_s",
                "init_noise",
                "machine_mode",
                "machine_bonus",
                "machine_gate",
                "gamma",
                "terrain",
            )
        }
    )
    venv = LocomotionVecEnv(env_params, ppo.n_envs, 0)
    vecnorm = VecNormalize.load(str(args.primitive / "vecnormalize.pkl"), venv)
    model = PPO.load(args.primitive / "policy.zip", env=vecnorm, device="cpu")
    curve = read_learning_curve(args.primitive / "learning_curve.csv")
    state = {
        "curve": curve,
        "wall_s": float(prim.meta.get("training", {}).get("wall_s", 0.0)),
        "env": env_params.model_dump(mode="json"),
        "ppo": ppo.model_dump(mode="json"),
        "converted_from": f"{prim.name}: policy.zip + vecnormalize.pkl (stable-baselines3)",
    }
    save_training_state(args.state, model, vecnorm, venv.batch.rng, state)
    print(json.dumps({"state": str(args.state), "samples": int(model.num_timesteps), "curve_rows": len(curve)}))


if __name__ == "__main__":
    main()
