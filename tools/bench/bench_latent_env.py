"""Latent-action environment (issue 23, phase 2): env steps/s against bare ``mj_step`` of the same model and
decimation, against the joint-target locomotion batch on the same terrain, and PPO samples/s end to end.

    uv run python tools/bench/bench_latent_env.py [--manifest integration/manifests/train-a1-latent-adaptive.toml]

Side by side in one run: per round, a block of the latent batch, a block of the joint-target batch (the same
environment parameters) and a block of bare ``mj_step`` on copies of the latent batch's MjData with its own
targets; ratios per round, median over rounds; one process, torch and onnxruntime on one thread.
"""

from __future__ import annotations

import argparse
import copy
import platform
import time

import mujoco
import numpy as np


def main() -> None:
    import gaitstack
    import torch
    from gaitstack_primitives.locomotion_batch import LocomotionBatch
    from gaitstack_tvae.latent_action_batch import LatentActionBatch

    parser = argparse.ArgumentParser()
    parser.add_argument("--manifest", default="integration/manifests/train-a1-latent-adaptive.toml")
    parser.add_argument("--steps", type=int, default=50, help="control steps per block")
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--envs", type=int, default=32)
    parser.add_argument("--ppo-samples", type=int, default=20480)
    args = parser.parse_args()
    torch.set_num_threads(1)
    manifest = gaitstack.load_manifest(args.manifest)
    task = manifest.task.params
    params = task.env.model_copy(update={"robot": manifest.robot.spec.name})
    print(
        f"machine: {platform.machine()}, Python {platform.python_version()}, MuJoCo {mujoco.__version__}; "
        f"robot {params.robot}, physics {params.physics_dt} s x decimation {params.decimation}, {args.envs} envs, "
        f"terrain {[t.name for t in params.terrain]}"
    )
    latent = LatentActionBatch(params, task.latent, args.envs, 0)
    joint = LocomotionBatch(params.model_copy(update={"kp": 80.0, "kd": 2.0}), args.envs, 0)
    latent.reset()
    joint.reset()
    rng = np.random.default_rng(0)

    def block(batch, actions):
        start = time.perf_counter()
        for a in actions:
            _, _, term, trunc, _ = batch.step(a)
            done = term | trunc
            if done.any():
                batch.reset(done)
        return time.perf_counter() - start

    rates: dict[str, list[float]] = {"latent": [], "joint": [], "bare": []}
    ratio_bare, ratio_joint = [], []
    n = args.steps * args.envs
    for _ in range(args.rounds):
        a_lat = rng.uniform(-0.3, 0.3, (args.steps, args.envs, latent.action_dim)).astype(np.float32)
        a_joint = rng.uniform(-0.2, 0.2, (args.steps, args.envs, joint.action_dim)).astype(np.float32)
        t_lat = block(latent, a_lat)
        t_joint = block(joint, a_joint)
        datas = [copy.copy(d) for d in latent.datas]
        ctrl = np.array([d.ctrl[latent.ix.actuators] for d in latent.datas])
        act = latent.ix.actuators
        start = time.perf_counter()
        for _s in range(args.steps):
            for i, d in enumerate(datas):
                d.ctrl[act] = ctrl[i]
                mujoco.mj_step(latent.model, d, params.decimation)
        t_bare = time.perf_counter() - start
        for key, t in (("latent", t_lat), ("joint", t_joint), ("bare", t_bare)):
            rates[key].append(n / t)
        ratio_bare.append(t_bare / t_lat)
        ratio_joint.append(t_joint / t_lat)
    med = {k: float(np.median(v)) for k, v in rates.items()}
    print("| form | env steps/s (median of rounds) |")
    print("|---|---|")
    print(f"| latent-action batch | {med['latent']:.0f} |")
    print(f"| joint-target batch, same environment | {med['joint']:.0f} |")
    print(f"| bare mj_step, same model and states | {med['bare']:.0f} |")
    print(
        f"latent / bare: {np.median(ratio_bare):.2f} ({min(ratio_bare):.2f}-{max(ratio_bare):.2f}); "
        f"latent / joint-target: {np.median(ratio_joint):.2f} ({min(ratio_joint):.2f}-{max(ratio_joint):.2f})"
    )

    from gaitstack_primitives.sb3_vec_env import LocomotionVecEnv
    from gaitstack_primitives.train_job import build_ppo
    from stable_baselines3.common.vec_env import VecNormalize

    ppo = task.ppo
    venv = VecNormalize(
        LocomotionVecEnv(params, ppo.n_envs, 0, batch=LatentActionBatch(params, task.latent, ppo.n_envs, 0)),
        gamma=ppo.gamma,
    )
    model = build_ppo(ppo, venv, 0)
    model.learn(ppo.n_envs * ppo.n_steps)
    start = time.perf_counter()
    model.learn(args.ppo_samples, reset_num_timesteps=False)
    wall = time.perf_counter() - start
    print(
        f"PPO end to end (the manifest's settings: {ppo.n_envs} envs x {ppo.n_steps} steps, minibatch "
        f"{ppo.batch_size}, {ppo.n_epochs} epochs, MLP {ppo.net_arch}): {args.ppo_samples / wall:.0f} samples/s "
        f"({args.ppo_samples} samples in {wall:.1f} s)"
    )


if __name__ == "__main__":
    main()
