"""How far a trained policy's Gaussian means lie past the action clip, and how often each joint plays its bound.

    uv run python tools/primitives/action_saturation.py results/primitives/train-humanoid22-walk/state [--best]
        [--envs 16] [--seconds 3] [--blend W] [--joints]

The policy of a training state (its last weights, or with ``--best`` the best held-out one) acts deterministically in
its own training environment, pushes off, from the environment's first resets; printed: the share of (tick, joint)
pairs whose mean |mu| > 1 (the environment clips actions to [-1, 1]: past it the action is the bound whatever mu is,
and PPO's gradient cannot move mu back, see gaitstack_primitives/bounded_mean_policy.py), the percentiles of |mu|,
and with ``--joints`` per actuator the share of ticks at the bound (|a| >= 0.99) and the 95th percentile of its torque
against its limit. ``--blend``: a reference curriculum's weight to play at (default: the state's).
"""

from __future__ import annotations

import argparse

import numpy as np
from gaitstack_primitives.torch_setup import import_torch
from gaitstack_primitives.train_job import model_from_state


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("state", help="a training-state folder (or a run folder holding one)")
    parser.add_argument("--best", action="store_true", help="the best held-out policy instead of the last")
    parser.add_argument("--envs", type=int, default=16)
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--blend", type=float, default=None)
    parser.add_argument("--joints", action="store_true", help="per actuator: ticks at the bound, torque p95")
    args = parser.parse_args()
    torch = import_torch()
    torch.set_num_threads(1)
    model, vecnorm, venv = model_from_state(args.state, args.envs, best=args.best)
    batch = venv.batch
    if args.blend is not None:
        batch.set_blend(args.blend)
    batch.randomizer.p = batch.randomizer.p.model_copy(update={"push_velocity": 0.0})
    obs = vecnorm.normalize_obs(venv.reset())
    means, actions, torques = [], [], []
    for _ in range(int(round(args.seconds / batch.control_dt))):
        with torch.no_grad():
            mu = model.policy.get_distribution(torch.as_tensor(obs, dtype=torch.float32)).distribution.mean.numpy()
        means.append(mu)
        actions.append(np.clip(mu, -1.0, 1.0))
        torques.append(np.array([d.actuator_force.copy() for d in batch.datas]))
        out, _, _, _ = venv.step(np.clip(mu, -1.0, 1.0))
        obs = vecnorm.normalize_obs(out)
    mu, a, tau = (np.abs(np.concatenate(x)) for x in (means, actions, torques))
    p50, p75, p90, p99, top = np.percentile(mu, [50, 75, 90, 99, 100])
    print(f"{args.state} ({'best' if args.best else 'last'} policy, {args.envs} environments, {args.seconds} s)")
    print(f"means past the clip (|mu| > 1): {np.mean(mu > 1):.2f} of (tick, joint) pairs; > 2: {np.mean(mu > 2):.2f}")
    print(f"|mu| percentiles: p50 {p50:.2f}  p75 {p75:.2f}  p90 {p90:.2f}  p99 {p99:.2f}  max {top:.2f}")
    print(f"ticks at the bound (|a| >= 0.99), all joints: {np.mean(a >= 0.99):.2f}")
    if args.joints:
        limit = batch.model.actuator_forcerange[:, 1]
        print("| actuator | ticks at the bound | mean abs action | torque p95 [N m] | limit [N m] |")
        print("|---|---|---|---|---|")
        for i in range(batch.model.nu):
            print(
                f"| {batch.model.actuator(i).name} | {np.mean(a[:, i] >= 0.99):.2f} | {np.mean(a[:, i]):.2f} | "
                f"{np.percentile(tau[:, i], 95):.1f} | {limit[i]:.0f} |"
            )


if __name__ == "__main__":
    main()
