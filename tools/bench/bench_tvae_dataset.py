"""Trajectories per second of the gaitstack-tvae data factory on one core, per gait, and what the
paper-sized set (90 000 trot + 90 000 bound one-second trajectories) would take.

    uv run python tools/bench/bench_tvae_dataset.py [--trajectories 400] [--robot a1]

Each gait's trajectories are drawn and planned as ``gaitstack tvae dataset`` plans them (successive
QPs, refinement, the chunk's batched exact rollout), in chunks of 200 on fresh QPs; the dynamics defect
and OSQP's iterations are reported beside the rate.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np
from threadpoolctl import threadpool_limits


def main() -> None:
    from gaitstack_tvae.body_from_robot import robot_description, sagittal_body
    from gaitstack_tvae.dataset_params import TrajectoryDatasetParams
    from gaitstack_tvae.trajectory_dataset import GAIT_IDS, plan_chunk
    from gaitstack_tvae.trajectory_qp import SagittalTrajectoryQP

    parser = argparse.ArgumentParser()
    parser.add_argument("--trajectories", type=int, default=400, help="per gait")
    parser.add_argument("--robot", default="a1")
    args = parser.parse_args()
    body = sagittal_body(robot_description(args.robot))
    print(f"machine: {platform.machine()}, Python {platform.python_version()}; robot {args.robot}, one thread\n")
    print("| gait | trajectories | trajectories/s | OSQP iterations per trajectory, median | defect median / max |")
    print("|---|---|---|---|---|")
    rates = {}
    for gait in GAIT_IDS:
        counts = {"trot_trajectories": args.trajectories if gait == "trot" else 0}
        counts["bound_trajectories"] = args.trajectories if gait == "bound" else 0
        p = TrajectoryDatasetParams(**counts, chunk=200)
        elapsed, parts = 0.0, []
        for index in range(-(-p.total // p.chunk)):
            start = time.perf_counter()
            qps = {g: SagittalTrajectoryQP(body, p.horizon, p.dt, p.mu, p.u_max, p.r_weights) for g in GAIT_IDS}
            parts.append(plan_chunk(p, body, qps, index))
            elapsed += time.perf_counter() - start
        defect = np.concatenate([a["defect"] for a in parts])
        iterations = np.concatenate([a["qp_iterations"] for a in parts])
        rates[gait] = p.total / elapsed
        print(
            f"| {gait} | {p.total} | {rates[gait]:.0f} | {np.median(iterations):.0f} | "
            f"{np.median(defect):.1e} / {defect.max():.1e} |"
        )
    mixed = 2.0 / (1.0 / rates["trot"] + 1.0 / rates["bound"])
    print(
        f"\nboth gaits, half each: {mixed:.0f} trajectories/s; the paper's 180 000 one-second trajectories "
        f"would take {180_000 / mixed / 60:.1f} min on this core (the paper: 8 min)"
    )


if __name__ == "__main__":
    with threadpool_limits(1):
        main()
