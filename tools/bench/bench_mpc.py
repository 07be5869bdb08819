"""Per-tick convex-MPC time over a 20 s a1 trot, horizons 10 and 20, sparse vs condensed.

The time of one MPC tick is everything the controller does for a solve: building the instance from
the state (reference, contact schedule, footholds), the Python update of the QP values and bounds,
and OSQP's solve. One core (OSQP is single-threaded; numpy/BLAS pinned to one thread). Also printed:
OSQP's own solve time (``info.solve_time``: the iterations; the update of the matrix values and its
refactorisation are in the tick but not in it) and the growth of the median tick per doubling of the
horizon.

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
        "| horizon | formulation | solves | median [ms] | p99 [ms] | max [ms] | OSQP solve median [ms] "
        "| OSQP iterations (median) | fell | real-time factor |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    medians: dict[tuple[int, str], float] = {}
    for horizon in (10, 20):
        for formulation in ("sparse", "condensed"):
            stack = api.build(
                api.loads_manifest(textwrap.dedent(MANIFEST.format(horizon=horizon, formulation=formulation)))
            )
            result = stack.run(write=False)
            times = np.array(stack.controller.solve_times) * 1e3
            osqp_ms = np.median(stack.controller.osqp_times) * 1e3
            medians[horizon, formulation] = float(np.median(times))
            c = result.metrics["controller"]
            print(
                f"| {horizon} | {formulation} | {len(times)} | {np.median(times):.2f} | {np.percentile(times, 99):.2f} | "
                f"{times.max():.2f} | {osqp_ms:.2f} | {c['osqp_iterations_median']:.0f} | {result.metrics['fell']} | "
                f"{result.metrics['realtime_factor']:.2f} |",
                flush=True,
            )
    for formulation in ("sparse", "condensed"):
        growth = medians[20, formulation] / medians[10, formulation]
        print(f"\n{formulation}: median tick x{growth:.2f} from horizon 10 to 20")


if __name__ == "__main__":
    main()
