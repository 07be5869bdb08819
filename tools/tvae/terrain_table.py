"""Issue 23's table: a policy's success, distance, speed tracking and gait per terrain type and level.

    uv run python tools/tvae/terrain_table.py MANIFEST POLICY [POLICY ...] [--episodes 10] [--vx 1.0] [--json OUT]

MANIFEST is the training manifest whose environment (curriculum grid, physics, randomisation off) the policies
are judged in (a run's ``library/<name>/train.toml`` is the one its policy was trained in); each POLICY a library entry folder: a latent-action policy (``tvae-latent-ppo``: its gait mode
is read from its primitive.json) or a joint-target primitive (``train-primitive``, the plain-PPO baseline).
Per (type, level): ``episodes`` robots start on the tile's platform (jitter as in training, held-out seed) under
a fixed forward command ``vx`` for the manifest's episode length, one episode each. Success: walked farther than
half a tile from the start (the curriculum's promotion distance) without a fall or a forbidden contact. Distance:
the mean straight-line distance from the start [m]; vx error: the mean |vx - vx_d| [m/s] over the steps before
an episode ended; bound: the share of steps in the bound decoder (latent policies).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np


def _batch(manifest, prim, episodes: int, seed: int, vx: float):
    from gaitstack_primitives.domain_randomization import RandomizationParams
    from gaitstack_primitives.env_params import CommandParams, LocomotionEnvParams
    from gaitstack_primitives.locomotion_batch import LocomotionBatch

    env: LocomotionEnvParams = manifest.task.params.env.model_copy(
        update={
            "robot": manifest.robot.spec.name,
            "commands": CommandParams(mode="fixed", fixed=(vx, 0.0, 0.0)),
            "randomization": RandomizationParams(),
        }
    )
    latent = prim.meta.get("latent")
    if latent is None:
        act = prim.meta["action"]
        env = env.model_copy(update={"kp": list(act["kp"]), "kd": list(act["kd"]), "action_scale": act["scale"]})
        return LocomotionBatch(env, episodes, seed)
    from gaitstack_tvae.latent_action import LatentActionParams
    from gaitstack_tvae.latent_action_batch import LatentActionBatch

    params = LatentActionParams.from_record(latent, model=str(prim.folder))
    return LatentActionBatch(env, params, episodes, seed)


def evaluate(manifest, folder: Path, episodes: int, vx: float, seed: int = 100_000) -> list[dict]:
    from gaitstack_primitives.gait_library import find_primitive
    from gaitstack_primitives.policy_export import OnnxPolicy

    prim = find_primitive(str(folder))
    policy = OnnxPolicy(prim.onnx_path)
    batch = _batch(manifest, prim, episodes, seed, vx)
    if policy.obs_size != batch.obs_spec.size:
        raise SystemExit(
            f"{folder}: the policy takes {policy.obs_size} observations, {manifest.source}'s environment gives "
            f"{batch.obs_spec.size}: judge it in the environment it was trained in (its train.toml)"
        )
    grid = batch.grid
    if grid is None:
        raise SystemExit(f"{manifest.source}: the environment has no curriculum grid to tabulate")
    rows = []
    for t, kind in enumerate(grid.params.types):
        for level in range(grid.params.levels):
            batch.rewind(seed + 1000 * t + level)
            batch.terrain_type[:] = t
            batch.level[:] = level
            obs = batch.reset()
            alive = np.ones(episodes, bool)
            failed = np.zeros(episodes, bool)
            err_sum, steps, bound = np.zeros(episodes), np.zeros(episodes), np.zeros(episodes)
            start = batch.spawn_xy.copy()
            final = np.zeros((episodes, 2))
            for _ in range(batch.max_steps):
                obs, _, term, trunc, info = batch.step(policy(obs))
                err_sum += alive * np.abs(info["base_lin_vel"][:, 0] - vx)
                steps += alive
                if "gait" in info:
                    bound += alive * info["gait"]
                now = batch.qpos[:, batch.ix.base_qpos : batch.ix.base_qpos + 2]
                final[alive] = now[alive]
                failed |= alive & term
                alive &= ~(term | trunc)
                if not alive.any():
                    break
            walked = np.linalg.norm(final - start, axis=1)
            success = ~failed & (walked > grid.params.tile / 2)
            rows.append(
                {
                    "policy": prim.name,
                    "terrain": kind,
                    "level": level,
                    "difficulty": grid.difficulty(level),
                    "success": float(success.mean()),
                    "falls": int(failed.sum()),
                    "distance_m": float(walked.mean()),
                    "vx_error": float((err_sum / np.maximum(steps, 1)).mean()),
                    "bound_share": float((bound / np.maximum(steps, 1)).mean()) if "gait" in info else None,
                }
            )
    return rows


def main() -> None:
    import gaitstack

    parser = argparse.ArgumentParser()
    parser.add_argument("manifest")
    parser.add_argument("policies", nargs="+")
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--vx", type=float, default=1.0)
    parser.add_argument("--json", default=None, help="write the rows here")
    args = parser.parse_args()
    manifest = gaitstack.load_manifest(args.manifest)
    rows = []
    for folder in args.policies:
        rows += evaluate(manifest, Path(folder), args.episodes, args.vx)
    print(f"vx_d = {args.vx} m/s, {args.episodes} episodes per cell, {manifest.task.params.env.episode_s} s")
    print("| policy | terrain | level | success | falls | distance [m] | vx error [m/s] | bound share |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        share = "-" if r["bound_share"] is None else f"{r['bound_share']:.2f}"
        print(
            f"| {r['policy']} | {r['terrain']} | {r['level']} | {r['success']:.2f} | {r['falls']} | "
            f"{r['distance_m']:.2f} | {r['vx_error']:.3f} | {share} |"
        )
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
