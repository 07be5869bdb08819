"""Max |torch - ONNX| action difference of a library primitive over observations visited in its
training environment (the ONNX graph takes the raw observation, SB3 the normalised one), and the
base path of the torch policy in its training environment against the ONNX primitive in a fresh
gaitstack run (controller ``primitive``, task track-velocity), same start, same command.

    uv run python tools/primitives/onnx_parity.py aliengo-trot-gated [--steps 500] [--path-s 2.0] [--vx 1.0]

The torch weights come from the primitive's training state (pickle-free), by default
``results/primitives/train-<name>/state`` (``--state DIR`` for another).

The two paths are two simulations of a chaotic system whose actions differ by ~1e-6, so they part
eventually; the figure is the largest base-position difference over the first ``--path-s`` seconds. An
imitation primitive's training environment starts it without a reference-state start for this (the default
pose at phase 0, as the run loop does).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from gaitstack_primitives.gait_library import find_primitive
from gaitstack_primitives.locomotion_env import LocomotionEnv
from gaitstack_primitives.policy_export import OnnxPolicy
from gaitstack_primitives.train_job import model_from_state

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("primitive")
    parser.add_argument("--steps", type=int, default=500)
    parser.add_argument("--path-s", type=float, default=2.0, help="seconds of base path compared (0: skip)")
    parser.add_argument("--vx", type=float, default=1.0, help="forward command of the path comparison [m/s]")
    parser.add_argument("--state", type=Path, default=None, help="training-state folder of the torch weights")
    parser.add_argument(
        "--best", action="store_true", help="the state's best evaluated policy (what a library entry got from it)"
    )
    args = parser.parse_args()
    prim = find_primitive(args.primitive, where="primitive")
    state = args.state or ROOT / "results" / "primitives" / f"train-{prim.name}" / "state"
    model = model_from_state(state, n_envs=1, best=args.best)[0]
    onnx = OnnxPolicy(prim.onnx_path)
    env = LocomotionEnv(prim.env_params())
    obs, _ = env.reset(seed=3)
    worst = 0.0
    for _ in range(args.steps):
        a, _ = model.predict(prim.normalize(obs), deterministic=True)
        worst = max(worst, float(np.max(np.abs(np.clip(a, -1, 1) - onnx(obs)[0]))))
        obs, _, term, trunc, _ = env.step(a)
        if term or trunc:
            obs, _ = env.reset()
    print(f"{prim.name}: max |torch - onnx| over {args.steps} visited observations: {worst:.2e}")
    if args.path_s > 0:
        gap = path_gap(prim, model, args.path_s, args.vx)  # (T,) [m], one per control step
        dt = args.path_s / len(gap) if len(gap) else 1.0
        marks = [s for s in (1.0, 2.0, 5.0, 10.0) if s < args.path_s] + [args.path_s]
        text = ", ".join(f"{s:g} s: {np.max(gap[: max(1, int(round(s / dt)))]) * 1000:.2f} mm" for s in marks)
        print(
            f"{prim.name}: base path, torch in the training env vs ONNX in a fresh gaitstack run at vx = {args.vx} "
            f"m/s, max |dp| over the first {text}"
        )


def path_gap(prim, model, seconds: float, vx: float) -> np.ndarray:
    """Base-position difference (T,) [m], one per control step, between the torch policy stepped in its training env and
    the ONNX primitive in the gaitstack run loop, over ``seconds`` at command (vx, 0, 0)."""
    from gaitstack import api
    from gaitstack_primitives.env_params import CommandParams

    params = prim.env_params(init_noise=0.0, commands=CommandParams(mode="fixed", fixed=(vx, 0.0, 0.0)))
    # an imitation primitive starts in the default pose at phase 0, as the run loop starts it (no reference-state start)
    params = params.model_copy(update={"imitation": params.imitation.model_copy(update={"reference_init": 0.0})})
    env = LocomotionEnv(params)
    obs, _ = env.reset(seed=0)
    steps = round(seconds / env.batch.control_dt)
    torch_path = []
    for _ in range(steps):
        a, _ = model.predict(prim.normalize(obs), deterministic=True)
        obs, _, term, _, _ = env.step(a)
        torch_path.append(env.batch.qpos[0, :3].copy())
        if term:
            break
    manifest = f"""
name = "onnx-path-{prim.name}"
[robot]
name = "{prim.meta["robot"]}"
[controller]
name = "primitive"
params = {{ name = "{prim.name}" }}
[task]
name = "track-velocity"
params = {{ duration = {seconds + 0.5}, stand_time = 0.0, command = [{vx}, 0.0, 0.0] }}
[run]
physics_dt = {env.batch.p.physics_dt}
control_dt = {env.batch.control_dt}
detect_falls = false
"""
    run = api.run(api.loads_manifest(manifest), write=False)
    walked = run.recording.base_pos[1 : len(torch_path) + 1]
    return np.linalg.norm(walked - np.array(torch_path)[: len(walked)], axis=1)


if __name__ == "__main__":
    main()
