"""The curriculum grid's two surfaces side by side: env steps per CPU-second of a training environment on
heightfield tiles against the same tiles as exact solids (``surface = "geoms"``), with the robots standing on every
level of every type.

    uv run python tools/bench/bench_grid_surface.py [--manifest integration/manifests/train-humanoid22-slope.toml]

Per round one block of each surface (interleaved, so a machine whose speed drifts slows both alike); the ratio per
round, the median over rounds. Actions are zero residuals (the reference's PD targets for an imitation env, the
default pose otherwise): what is timed is the physics, contacts and the batch's Python, not a policy. One process,
one thread.
"""

from __future__ import annotations

import argparse
import platform
import time

import mujoco
import numpy as np


def main() -> None:
    import gaitstack
    from gaitstack_primitives.locomotion_batch import LocomotionBatch

    parser = argparse.ArgumentParser()
    parser.add_argument("--manifest", default="integration/manifests/train-humanoid22-slope.toml")
    parser.add_argument("--steps", type=int, default=100, help="control steps per block")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--envs", type=int, default=32)
    args = parser.parse_args()
    manifest = gaitstack.load_manifest(args.manifest)
    params = manifest.task.params.env.model_copy(update={"robot": manifest.robot.spec.name})
    grid = [t for t in params.terrain if t.name == "curriculum-grid"]
    if not grid:
        raise SystemExit(f"{args.manifest} trains on no curriculum-grid terrain")
    print(
        f"machine: {platform.machine()}, Python {platform.python_version()}, MuJoCo {mujoco.__version__}; {args.manifest}"
    )
    batches = {}
    for surface in ("heightfield", "geoms"):
        terrain = [
            t.model_copy(update={"params": {**t.params, "surface": surface}}) if t.name == "curriculum-grid" else t
            for t in params.terrain
        ]
        batch = LocomotionBatch(params.model_copy(update={"terrain": terrain}), args.envs, seed=0)
        batch.level[:] = np.arange(args.envs) % batch.grid.params.levels  # every level in use
        batch.reset()
        batches[surface] = batch
    rates: dict[str, list[float]] = {s: [] for s in batches}
    for _ in range(args.rounds):
        for surface, batch in batches.items():
            action = np.zeros((batch.num_envs, batch.action_dim))
            t0 = time.process_time()
            for _ in range(args.steps):
                _, _, terminated, truncated, _ = batch.step(action)
                done = terminated | truncated
                if done.any():
                    batch.reset(done)
            rates[surface].append(args.steps * batch.num_envs / (time.process_time() - t0))
    ratio = np.array(rates["geoms"]) / np.array(rates["heightfield"])
    for surface, r in rates.items():
        print(
            f"{surface:12s} median {np.median(r):7.0f} env steps per CPU-s (rounds {', '.join(f'{x:.0f}' for x in r)})"
        )
    print(f"geoms / heightfield: median {np.median(ratio):.2f} (min {ratio.min():.2f}, max {ratio.max():.2f})")


if __name__ == "__main__":
    main()
