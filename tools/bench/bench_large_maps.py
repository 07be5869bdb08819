"""Large occupancy maps: load, inflate and plan time and peak memory against map size.

Each size runs in a fresh process (so that its peak resident memory, ``ru_maxrss``, is its own): a
generated walled map of rooms (``random_rooms_map``, 0.05 m cells, 40 blocks) is written as PGM +
map_server YAML, then timed through the code ``gaitstack plan`` runs: ``load_map`` (YAML + image ->
ROS values), ``inflate`` (robot radius 0.2 m: Euclidean distance transform) and one RRT-Connect query
between free cells near opposite corners, its extension step scaled to the map (``step_length`` =
size / 100 cells, at least the default 10) within its own budget (``samples_per_loop x max_loops``).

    uv run python tools/bench/bench_large_maps.py [--sizes 1000 2000 4000 8000]
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def one_size(size: int, folder: Path) -> dict:
    from gaitstack_planner_rrt.generated_maps import random_rooms_map
    from gaitstack_planner_rrt.ros_map import load_map
    from gaitstack_planner_rrt.rrt_connect import RRTConnect
    from PIL import Image

    grid = random_rooms_map(np.random.default_rng(0), rows=size, cols=size, n_boxes=40)
    pixels = np.where(np.flipud(grid.data) == 100, 0, 254).astype(np.uint8)
    Image.fromarray(pixels, mode="L").save(folder / "map.pgm")
    del grid, pixels
    (folder / "map.yaml").write_text(
        "image: map.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.perf_counter()
    loaded = load_map(folder / "map.yaml")
    t_load = time.perf_counter() - t0
    t0 = time.perf_counter()
    inflated = loaded.inflate(0.2)
    t_inflate = time.perf_counter() - t0
    free = ~inflated.blocked
    margin = max(size // 20, 5)
    corner = np.argwhere(free[margin : 2 * margin, margin : 2 * margin])[0] + margin
    far = np.argwhere(free[-2 * margin : -margin, -2 * margin : -margin])[-1] + size - 2 * margin
    start, goal = corner[::-1] + 0.5, far[::-1] + 0.5
    from gaitstack_planner_rrt.planning_result import PlanningError
    from gaitstack_planner_rrt.rrt_params import RRTParams

    planner = RRTConnect(RRTParams(step_length=max(10.0, size / 100)))
    t0 = time.perf_counter()
    try:
        result = planner.plan(inflated, start, goal, np.random.default_rng(0))
    except PlanningError:
        result = None
    t_plan = time.perf_counter() - t0
    return {
        "size": size,
        "cells_m": size * size / 1e6,
        "load_s": t_load,
        "inflate_s": t_inflate,
        "plan_s": t_plan,
        "plan_samples": result.iterations if result else None,
        "step_length": planner.params.step_length,
        "plan_budget": planner.params.max_loops * planner.params.samples_per_loop,
        "plan_ok": result is not None,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "rss_before_load_mb": rss_before / 1024,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 2000, 4000, 8000])
    parser.add_argument("--one", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        with tempfile.TemporaryDirectory() as tmp:
            print(json.dumps(one_size(args.one, Path(tmp))))
        return
    print(
        "| cells | load [s] | inflate [s] | RRT-Connect [s] | step [cells] | samples (budget) | path | peak RSS [MB] | RSS per cell [B] |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for size in args.sizes:
        out = subprocess.run(
            [sys.executable, __file__, "--one", str(size)], capture_output=True, text=True, check=True
        ).stdout
        r = json.loads(out.strip().splitlines()[-1])
        per_cell = (r["peak_rss_mb"] - r["rss_before_load_mb"]) * 1024 * 1024 / (size * size)
        print(
            f"| {size} x {size} | {r['load_s']:.2f} | {r['inflate_s']:.2f} | {r['plan_s']:.2f} | {r['step_length']:.0f} "
            f"| {r['plan_samples']} ({r['plan_budget']}) "
            f"| {'found' if r['plan_ok'] else 'none'} | {r['peak_rss_mb']:.0f} | {per_cell:.1f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
