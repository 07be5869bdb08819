"""Per-tick convex-MPC time over a 20 s a1 trot, horizons 10 and 16, sparse vs condensed.

The time of one MPC tick is everything the controller does for a solve: building the instance from
the state (reference, contact schedule, footholds), the Python update of the QP values and bounds,
and OSQP's solve. One core (OSQP is single-threaded; numpy/BLAS pinned to one thread).

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 uv run python tools/bench/bench_mpc.py
"""

from __future__ import annotations

import os
import platform
import textwrap

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np
from gaitstack import api

MANIFEST = """
name = "bench-mpc"
[robot]
name = "a1"
[controller]
name = "convex-mpc"
params = {{ gait = "trot", horizon = {horizon}, formulation = "{formulation}" }}
[task]
name = "track-velocity"
params = {{ duration = 20.0, stand_time = 1.0, command = [0.5, 0.0, 0.2] }}
"""


def main() -> None:
    print(f"machine: {platform.machine()}, Python {platform.python_version()}, 1 thread")
    print("workload: a1 trot, 20 s (1 s standing, then vx 0.5 m/s, yaw rate 0.2 rad/s), MPC every 10 ms\n")
    print(
        "| horizon | formulation | solves | median [ms] | p99 [ms] | max [ms] | OSQP iterations (median) | fell | real-time factor |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for horizon in (10, 16):
        for formulation in ("sparse", "condensed"):
            stack = api.build(
                api.loads_manifest(textwrap.dedent(MANIFEST.format(horizon=horizon, formulation=formulation)))
            )
            result = stack.run(write=False)
            times = np.array(stack.controller.solve_times) * 1e3
            c = result.metrics["controller"]
            print(
                f"| {horizon} | {formulation} | {len(times)} | {np.median(times):.2f} | {np.percentile(times, 99):.2f} | "
                f"{times.max():.2f} | {c['osqp_iterations_median']:.0f} | {result.metrics['fell']} | "
                f"{result.metrics['realtime_factor']:.2f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
