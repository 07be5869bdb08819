"""gaitstack's RRT family side by side with OMPL on the same inflated grids and queries.

Maps: the three real maps in $GAITSTACK_DATA/maps (when set) and 5 generated ones; 10 start/goal
queries per map, drawn among free cells with a grid path between them (so every query is solvable).
Robot radius 0.1 m (the maps' own scale). Then the growth of the RRT-Connects' median time to first
path with the map's size (generated maps of 1 to 8 times the cells, clutter of the same density). OMPL plans in a 2-D real vector space over the map with a
validity checker on the *same* inflated grid (a Python callback), checking resolution equal to our
0.5-cell check step, range equal to our 10-cell step; its paths are simplified with
``simplifySolution``. Beside them the registered ``ompl-rrt-connect`` and ``ompl-rrt`` planners
(gaitstack_planner_rrt.ompl_planners: the same OMPL planners behind the gaitstack interface, each
motion checked in one numpy call on the grid instead of a Python callback per state). Lengths are
relative to the shortest 8-connected grid path (grid A*).

    uv run python tools/bench/bench_planners.py [--queries 10]
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import gaitstack
import numpy as np
from gaitstack_planner_rrt.dwa import DWA
from gaitstack_planner_rrt.generated_maps import random_rooms_map
from gaitstack_planner_rrt.grid_shortest_path import grid_graph, shortest_length_cells
from gaitstack_planner_rrt.planning_result import PlanningError
from gaitstack_planner_rrt.ros_map import load_map
from gaitstack_planner_rrt.rrt import RRT
from gaitstack_planner_rrt.rrt_connect import RRTConnect, RRTConnectParams
from gaitstack_planner_rrt.rrt_star import RRTStar, RRTStarParams

ROOT = Path(__file__).resolve().parents[2]
REAL = ["turtlebot3_world/map.yaml", "nav2_depot/depot.yaml", "lse_arena/lse_arena.yaml"]
RADIUS = 0.1


def queries(inflated, graph, rng, n):
    free = np.argwhere(~inflated.blocked)
    out = []
    while len(out) < n:
        (r1, c1), (r2, c2) = free[rng.integers(len(free), size=2)]
        s, g = np.array([c1 + 0.5, r1 + 0.5]), np.array([c2 + 0.5, r2 + 0.5])
        ref = shortest_length_cells(inflated, s, g, graph)
        if np.isfinite(ref) and ref > 10:
            out.append((s, g, ref))
    return out


def ompl_planner(kind: str):
    from gaitstack_planner_rrt.ompl_planners import grid_setup
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LogLevel.LOG_ERROR)

    def plan(inflated, start, goal, budget=1.0):
        # OMPL's own motion checks: a Python state callback every 0.5 cells along each motion
        space, ss = grid_setup(inflated, start, goal)
        ss.getSpaceInformation().setStateValidityCheckingResolution(0.5 / space.getMaximumExtent())
        planner = (og.RRTConnect if kind == "RRTConnect" else og.RRT)(ss.getSpaceInformation())
        planner.setRange(10.0)
        ss.setPlanner(planner)
        solved = ss.solve(budget)
        if not solved or not ss.haveExactSolutionPath():
            return None
        first = ss.getLastPlanComputationTime()
        ss.simplifySolution()
        p = ss.getSolutionPath()
        path = np.array([[p.getState(i)[0], p.getState(i)[1]] for i in range(p.getStateCount())])
        return first, path

    return plan


def growth(ours: dict, theirs: dict, n_queries: int) -> None:
    """Median time to first path on generated maps of 1, 2, 4 and 8 times 200 x 200 cells (boxes in
    proportion to the area, so the clutter's density stays), and its growth per doubling of cells."""
    names = [n for n in ours if "rrt-connect" in n] + [n for n in theirs if "RRTConnect" in n]
    sides = [200, 283, 400, 566]
    medians: dict[str, list[float]] = {name: [] for name in names}
    for side in sides:
        times: dict[str, list[float]] = {name: [] for name in names}
        for k in range(3):
            grid = random_rooms_map(np.random.default_rng(200 + k), side, side, n_boxes=int(25 * (side / 200) ** 2))
            inflated = grid.inflate(RADIUS)
            graph = grid_graph(inflated)
            for q, (s, g, _ref) in enumerate(queries(inflated, graph, np.random.default_rng(7), n_queries)):
                for name in names:
                    if name in ours:
                        try:
                            times[name].append(
                                ours[name].plan(inflated, s, g, np.random.default_rng(q)).time_to_first_path_s
                            )
                        except PlanningError:
                            times[name].append(np.inf)
                    else:
                        out = theirs[name](inflated, s, g)
                        times[name].append(np.inf if out is None else out[0])
        for name in names:
            medians[name].append(float(np.median(times[name])) * 1e3)
    print(
        f"\nGrowth with the map: generated rooms maps, 3 maps x {n_queries} queries per size, median time to first path [ms]\n"
    )
    print("| planner | " + " | ".join(f"{s} x {s}" for s in sides) + " | growth per doubling of cells |")
    print("|---|" + "---|" * (len(sides) + 1))
    for name in names:
        m = np.array(medians[name])
        per_doubling = float(np.exp(np.polyfit(np.arange(len(sides)), np.log(m), 1)[0]))
        print(f"| {name} | " + " | ".join(f"{v:.2f}" for v in m) + f" | {per_doubling:.2f}x |")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--queries", type=int, default=10)
    args = parser.parse_args()
    maps = []
    shared = (gaitstack.data_dir() or Path("/nonexistent-GAITSTACK_DATA")) / "maps"
    for rel in REAL:
        if (shared / rel).is_file():
            maps.append((rel.split("/")[0], load_map(shared / rel)))
    for k in range(5):
        maps.append((f"generated-{k}", random_rooms_map(np.random.default_rng(100 + k))))
    ours = {
        "gaitstack rrt-connect (32 classic samples, then rounds of 8 -> 128)": RRTConnect(),
        # every sample the classic way: the implementation before the batched rounds (issue 21)
        "gaitstack rrt-connect (classic only)": RRTConnect(RRTConnectParams(classic_samples=10**9)),
        "gaitstack rrt": RRT(),
        "gaitstack rrt-star (0.2 s)": RRTStar(RRTStarParams(time_budget=0.2)),
    }
    try:
        from gaitstack_planner_rrt.ompl_planners import OMPLPlanner

        ours["ompl-rrt-connect (grid motion check)"] = OMPLPlanner("RRTConnect", "ompl-rrt-connect")
        ours["ompl-rrt (grid motion check)"] = OMPLPlanner("RRT", "ompl-rrt")
    except gaitstack.GaitstackError as exc:
        print(f"{exc}", file=sys.stderr)
    theirs = {}
    try:
        theirs = {"OMPL RRTConnect": ompl_planner("RRTConnect"), "OMPL RRT": ompl_planner("RRT")}
    except ImportError:
        print("ompl not installed: the workspace installs it (gaitstack-planner-rrt[ompl])", file=sys.stderr)
    stats = {name: {"ok": 0, "n": 0, "t": [], "ratio": [], "invalid": 0} for name in [*ours, *theirs]}
    n_queries = 0
    for _map_name, grid in maps:
        inflated = grid.inflate(RADIUS)
        graph = grid_graph(inflated)
        for q, (s, g, ref) in enumerate(queries(inflated, graph, np.random.default_rng(7), args.queries)):
            n_queries += 1
            for name, planner in ours.items():
                st = stats[name]
                st["n"] += 1
                try:
                    r = planner.plan(inflated, s, g, np.random.default_rng(q))
                except PlanningError:
                    continue
                st["ok"] += 1
                st["t"].append(r.time_to_first_path_s)
                st["ratio"].append(r.length_cells / ref)
                st["invalid"] += not inflated.path_free(r.path, 0.5)
            for name, plan in theirs.items():
                st = stats[name]
                st["n"] += 1
                out = plan(inflated, s, g)
                if out is None:
                    continue
                first, path = out
                st["ok"] += 1
                st["t"].append(first)
                st["ratio"].append(float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) / ref)
                st["invalid"] += not inflated.path_free(path, 0.5)
    print(
        f"machine: {platform.machine()}, Python {platform.python_version()}; {len(maps)} maps "
        f"({', '.join(m for m, _ in maps)}), {n_queries} queries, robot radius {RADIUS} m\n"
    )
    print(
        "| planner | success | time to first path median / p95 [ms] | smoothed length / grid A* median / p95 | "
        "paths colliding at the 0.5-cell check step |"
    )
    print("|---|---|---|---|---|")
    for name, st in stats.items():
        t = np.array(st["t"]) * 1e3
        ratio = np.array(st["ratio"])
        print(
            f"| {name} | {st['ok']}/{st['n']} | {np.median(t):.2f} / {np.percentile(t, 95):.2f} | "
            f"{np.median(ratio):.3f} / {np.percentile(ratio, 95):.3f} | {st['invalid']} |"
        )
    growth(ours, theirs, args.queries)
    # DWA step time on the TurtleBot3 map (or the first map), random free poses
    grid = maps[0][1].inflate(0.1)
    dwa = DWA()
    rng = np.random.default_rng(0)
    free = np.argwhere(~grid.blocked)
    times = []
    for _ in range(300):
        (r, c), (r2, c2) = free[rng.integers(len(free), size=2)]
        xy = grid.grid.grid_to_world(np.array([c + 0.5, r + 0.5]))
        goal = grid.grid.grid_to_world(np.array([c2 + 0.5, r2 + 0.5]))
        start = time.perf_counter()
        dwa.step(grid, np.array([xy[0], xy[1], rng.uniform(-np.pi, np.pi)]), 0.2, 0.0, np.array([xy, goal]))
        times.append(time.perf_counter() - start)
    t = np.array(times) * 1e3
    print(
        f"\nDWA step on {maps[0][0]} ({dwa.params.v_samples} x {dwa.params.w_samples} samples, "
        f"{dwa.params.horizon} s rollouts): median {np.median(t):.2f} ms, p95 {np.percentile(t, 95):.2f} ms, "
        f"max {t.max():.2f} ms"
    )
    sys.stdout.flush()
    os._exit(0)  # skip OMPL's nanobind leak report at interpreter exit


if __name__ == "__main__":
    main()
