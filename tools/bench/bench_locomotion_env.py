"""Environment steps per second of gaitstack/Locomotion-v0 against the bare MuJoCo step rate of the
same model and decimation, and PPO end-to-end samples per second.

    uv run python tools/bench/bench_locomotion_env.py [--robot aliengo] [--ppo-samples 40000]
    uv run python tools/bench/bench_locomotion_env.py --manifest integration/manifests/train-humanoid22-walk.toml

With ``--manifest`` the environment and the PPO settings are a training manifest's (the humanoid
imitation environment, for one); otherwise the aliengo trot environment of issue 5.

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
    parser.add_argument("--manifest", default=None, help="a train-primitive manifest: its env and PPO settings")
    args = parser.parse_args()
    torch.set_num_threads(1)
    ppo_params = None
    if args.manifest:
        import gaitstack

        manifest = gaitstack.load_manifest(args.manifest)
        params = manifest.task.params.env.model_copy(update={"robot": manifest.robot.spec.name})
        ppo_params = manifest.task.params.ppo
        args.robot = params.robot
    else:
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
            n_act = env.batch.n if envs == 1 else batch.n
            actions = rng.uniform(-0.2, 0.2, (args.steps, envs, n_act)).astype(np.float32)  # as SB3 sends them
            start = time.perf_counter()
            env_block(actions)
            t_env = time.perf_counter() - start
            datas = [copy.copy(d) for d in live]  # the bare step runs from the env's own states (same contacts)
            # and, as the env does, writes a new control into every MjData before each step (q_default +
            # scale * action: the env's own targets, but for a residual imitation env, which adds the reference)
            source = env.batch if envs == 1 else batch
            targets = source.q_default + params.action_scale * actions
            act = source.ix.actuators
            start = time.perf_counter()
            for s in range(args.steps):
                for i, d in enumerate(datas):
                    d.ctrl[act] = targets[s, i]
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

    if ppo_params is not None:
        from gaitstack_primitives.train_job import build_ppo

        venv = VecNormalize(LocomotionVecEnv(params, ppo_params.n_envs, seed=0), gamma=ppo_params.gamma)
        model = build_ppo(ppo_params, venv, 0)
        model.learn(ppo_params.n_envs * ppo_params.n_steps)
        start = time.perf_counter()
        model.learn(args.ppo_samples, reset_num_timesteps=False)
        wall = time.perf_counter() - start
        print(
            f"\nPPO end to end (the manifest's settings: {ppo_params.n_envs} envs x {ppo_params.n_steps} steps, "
            f"minibatch {ppo_params.batch_size}, {ppo_params.n_epochs} epochs, MLP {ppo_params.net_arch}): "
            f"{args.ppo_samples / wall:.0f} samples/s ({args.ppo_samples} samples in {wall:.1f} s)"
        )
        return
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
