"""amcl: time per filter update (motion + likelihood field + resampling) on one core, its parts, and
beside it the step of the run it serves (a1 under convex-mpc, one 2 ms control tick of the run loop).

A 40 x 40 m room at 0.05 m cells; 2000 particles; scans of 270 beams (max_beams = 270) and of nav2's
default 60; 200 updates, median and p90; the parts and the estimate (the heaviest particle cluster's
mean) timed in the same loop.

    uv run python tools/bench/bench_amcl.py
"""

from __future__ import annotations

import math
import time

import numpy as np


def main() -> None:
    from gaitstack_localization.amcl import AMCL, AMCLParams, LikelihoodField, likelihood_field_weights
    from threadpoolctl import threadpool_limits

    threadpool_limits(1)
    n = 800
    occupied = np.zeros((n, n), bool)
    occupied[[0, -1], :] = occupied[:, [0, -1]] = True
    rng = np.random.default_rng(0)
    for _ in range(80):
        r, c = rng.integers(10, n - 30, 2)
        occupied[r : r + 20, c : c + 20] = True
    field = LikelihoodField.from_occupancy(occupied, ~occupied, 0.05, (0.0, 0.0), 2.0)
    print(
        "| particles | beams | update [ms] median / p90 | of it the likelihood field [ms] median | estimate [ms] median |"
    )
    print("|---|---|---|---|---|")
    for beams in (270, 60):
        amcl = AMCL(
            AMCLParams(min_particles=2000, max_particles=2000, max_beams=beams, update_min_d=0.0, update_min_a=0.0)
        )
        amcl.reset(field, (20.0, 20.0, 0.0))
        angles = np.linspace(-math.radians(135), math.radians(135), 1081)
        ranges = rng.uniform(0.5, 20.0, 1081)
        odom = np.zeros(3)
        amcl.update(odom, ranges, angles, 30.0)
        times, likelihood, estimates = [], [], []
        for _ in range(200):
            odom = odom + np.array([0.05, 0.0, 0.01])
            start = time.perf_counter()
            amcl.update(odom, ranges, angles, 30.0)
            times.append(time.perf_counter() - start)
            start = time.perf_counter()
            likelihood_field_weights(amcl.particles, ranges, angles, field, amcl.p, 30.0)
            likelihood.append(time.perf_counter() - start)
            start = time.perf_counter()
            amcl.estimate()  # the heaviest cluster's mean (asked once per filter update by the localiser)
            estimates.append(time.perf_counter() - start)
        ms, lk = np.array(times) * 1e3, np.array(likelihood) * 1e3
        print(
            f"| {len(amcl.particles)} | {beams} | {np.median(ms):.2f} / {np.percentile(ms, 90):.2f} | "
            f"{np.median(lk):.2f} | {np.median(estimates) * 1e3:.2f} |",
            flush=True,
        )
    tick = run_loop_tick_ms()
    print(
        f"\nrun loop, a1 trotting under convex-mpc: {tick:.2f} ms per 2 ms control tick (mean over a 4 s run, build excluded)"
    )


def run_loop_tick_ms() -> float:
    """Wall time of one control tick of a1 trotting under convex-mpc in the run loop [ms], median."""
    import gaitstack

    text = """
name = "bench-tick"
[robot]
name = "a1"
[controller]
name = "convex-mpc"
[task]
name = "track-velocity"
params = { duration = 4.0, stand_time = 0.5, command = [0.4, 0.0, 0.0] }
"""
    stack = gaitstack.build(gaitstack.loads_manifest(text))
    start = time.perf_counter()
    result = stack.run(write=False)
    return (time.perf_counter() - start) / result.metrics["ticks"] * 1e3


if __name__ == "__main__":
    main()
