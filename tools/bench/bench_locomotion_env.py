"""Environment steps per second of gaitstack/Locomotion-v0 against the bare MuJoCo step rate of the
same model and decimation, and PPO end-to-end samples per second.

    uv run python tools/bench/bench_locomotion_env.py [--robot aliengo] [--ppo-samples 40000]

Side by side in one run (ratios of alternating env and bare blocks, median over rounds), one
process, torch pinned to one thread. "bare" steps copies of the
environments' own B MjData (same states, same contacts) with ``mj_step(model, data, decimation)``
and nothing else.
"""

from __future__ import annotations

import argparse
import copy
import platform
import time

import mujoco
import numpy as np


def main() -> None:
    import gaitstack_primitives  # noqa: F401  (registers the env id)
    import torch
    from gaitstack_primitives.env_params import LocomotionEnvParams
    from gaitstack_primitives.locomotion_batch import LocomotionBatch
    from gaitstack_primitives.locomotion_env import LocomotionEnv

    parser = argparse.ArgumentParser()
    parser.add_argument("--robot", default="aliengo")
    parser.add_argument("--steps", type=int, default=60, help="control steps per block")
    parser.add_argument("--rounds", type=int, default=7, help="alternating env / bare blocks per batch size")
    parser.add_argument("--ppo-samples", type=int, default=40960)
    args = parser.parse_args()
    torch.set_num_threads(1)
    params = LocomotionEnvParams(robot=args.robot, reward_machine="trot")
    print(
        f"machine: {platform.machine()}, {platform.python_version()}, MuJoCo {mujoco.__version__}; robot "
        f"{args.robot}, physics {params.physics_dt} s x decimation {params.decimation}"
    )
    print("| form | envs | env steps/s | bare mj_step steps/s | env / bare, median (range) of the rounds |")
    print("|---|---|---|---|---|")
    rng = np.random.default_rng(0)
    for label, envs in (
        ("gymnasium env", 1),
        ("vectorised (LocomotionVecEnv batch)", 16),
        ("vectorised (LocomotionVecEnv batch)", 64),
        ("vectorised (LocomotionVecEnv batch)", 256),
    ):
        if envs == 1:
            env = LocomotionEnv(params)
            env.reset(seed=0)
            model, live = env.batch.model, env.batch.datas

            def env_block(actions, env=env):
                for a in actions:
                    _, _, term, trunc, _ = env.step(a[0])
                    if term or trunc:
                        env.reset()
        else:
            batch = LocomotionBatch(params, envs)
            batch.reset()
            model, live = batch.model, batch.datas

            def env_block(actions, batch=batch):
                for a in actions:
                    _, _, term, trunc, _ = batch.step(a)
                    done = term | trunc
                    if done.any():
                        batch.reset(done)

        # alternate env and bare blocks and take the median of the per-round ratios: the machine's
        # speed drifts by tens of percent over a minute, and a ratio of two blocks run far apart
        # measured that drift, not the env's overhead
        ratios, env_rates, bare_rates = [], [], []
        for _ in range(args.rounds):
            actions = rng.uniform(-0.2, 0.2, (args.steps, envs, 12)).astype(np.float32)  # as SB3 sends them
            start = time.perf_counter()
            env_block(actions)
            t_env = time.perf_counter() - start
            datas = [copy.copy(d) for d in live]  # the bare step runs from the env's own states (same contacts)
            start = time.perf_counter()
            for _ in range(args.steps):
                for d in datas:
                    mujoco.mj_step(model, d, params.decimation)
            t_bare = time.perf_counter() - start
            n = args.steps * envs
            env_rates.append(n / t_env)
            bare_rates.append(n / t_bare)
            ratios.append(t_bare / t_env)
        print(
            f"| {label} | {envs} | {np.median(env_rates):.0f} | {np.median(bare_rates):.0f} | "
            f"{np.median(ratios):.2f} ({min(ratios):.2f}-{max(ratios):.2f}) |",
            flush=True,
        )

    from gaitstack_primitives.sb3_vec_env import LocomotionVecEnv
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    venv = VecNormalize(LocomotionVecEnv(params, 64, seed=0), gamma=0.99)
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=48,
        batch_size=768,
        n_epochs=5,
        device="cpu",
        verbose=0,
        seed=0,
        policy_kwargs={"net_arch": {"pi": [256, 128, 32], "vf": [256, 128, 32]}, "activation_fn": torch.nn.LeakyReLU},
    )
    model.learn(3072)
    start = time.perf_counter()
    model.learn(args.ppo_samples, reset_num_timesteps=False)
    wall = time.perf_counter() - start
    print(
        f"\nPPO end to end (64 envs x 48 steps, minibatch 768, 5 epochs, MLP 256-128-32): "
        f"{args.ppo_samples / wall:.0f} samples/s ({args.ppo_samples} samples in {wall:.1f} s)"
    )


if __name__ == "__main__":
    main()
