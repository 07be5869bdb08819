"""Max |torch - ONNX| action difference of a library primitive over observations visited in its
training environment (the ONNX graph takes the raw observation, SB3 the normalised one).

    uv run python tools/primitives/onnx_parity.py aliengo-trot-gated [--steps 500]
"""

from __future__ import annotations

import argparse

import numpy as np
from gaitstack_primitives.env_params import LocomotionEnvParams
from gaitstack_primitives.gait_library import find_primitive
from gaitstack_primitives.locomotion_env import LocomotionEnv
from gaitstack_primitives.policy_export import OnnxPolicy


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("primitive")
    parser.add_argument("--steps", type=int, default=500)
    args = parser.parse_args()
    from stable_baselines3 import PPO

    prim = find_primitive(args.primitive, where="primitive")
    meta, norm = prim.meta, prim.meta["normalizer"]
    model = PPO.load(prim.folder / "policy.zip", device="cpu")
    onnx = OnnxPolicy(prim.onnx_path)
    act = meta["action"]
    rm = meta["reward_machine"]
    env = LocomotionEnv(LocomotionEnvParams(robot=meta["robot"], reward_machine=rm["name"] if rm else None,
                                            kp=act["kp"][0], kd=act["kd"][0], action_scale=act["scale"],
                                            heading_gain=(meta.get("heading") or {}).get("gain", 0.0)))
    mean, std = np.array(norm["mean"]), np.sqrt(np.array(norm["var"]) + norm["epsilon"])
    obs, _ = env.reset(seed=3)
    worst = 0.0
    for _ in range(args.steps):
        x = np.clip((obs - mean) / std, -norm["clip"], norm["clip"]).astype(np.float32)
        a, _ = model.predict(x, deterministic=True)
        worst = max(worst, float(np.max(np.abs(np.clip(a, -1, 1) - onnx(obs)[0]))))
        obs, _, term, trunc, _ = env.step(a)
        if term or trunc:
            obs, _ = env.reset()
    print(f"{prim.name}: max |torch - onnx| over {args.steps} visited observations: {worst:.2e}")


if __name__ == "__main__":
    main()
