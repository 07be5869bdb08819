"""Global localisation from a uniform start on the real maps: travel until AMCL converges, 10 seeds.

The filter alone, on scans simulated on the occupancy grid (``grid_scan``: 1081 beams over 270 deg,
0.1-30 m, 1 cm noise): the robot walks the RRT-Connect route of each map's navigation manifest at
0.4 m/s, a scan every 0.25 s; odometry drifts as the ``amcl`` localiser's default model. Each seed draws
the particles, the odometry errors and the scan noise anew. A run converges when the position error
falls below 0.25 m and stays there for the rest of the route; the figure is the travel until then.

    uv run python tools/localization/global_localization.py [--seeds 10] [--max-particles 2000 5000]

Needs GAITSTACK_DATA (the maps). Writes results/localization/global_localization.{md,json}.
"""

from __future__ import annotations

import argparse
import json
import math
import types
from pathlib import Path

import numpy as np

ROUTES = {  # map, scale, start, goal: the navigation manifests'
    "turtlebot3_world": ("maps/turtlebot3_world/map.yaml", 2.5, (-5.0, -1.25), (4.5, 1.25)),
    "nav2_depot": ("maps/nav2_depot/depot.yaml", 1.0, (3.0, 3.0), (27.0, 8.5)),
}


def route_poses(grid, start, goal, step=0.1) -> np.ndarray:
    """(n, 3) poses every ``step`` m along the planned route, heading along it."""
    from gaitstack import component_ref

    inflated = grid.inflate(0.6)
    planner = component_ref("planners").of("rrt-connect", step_length=10.0).build()
    result = planner.plan(
        inflated, grid.world_to_grid(np.array(start)), grid.world_to_grid(np.array(goal)), np.random.default_rng(0)
    )
    points = grid.grid_to_world(result.path)
    poses = []
    for a, b in zip(points[:-1], points[1:], strict=True):
        length = float(np.linalg.norm(b - a))
        heading = math.atan2(b[1] - a[1], b[0] - a[0])
        for s in np.arange(0.0, length, step):
            p = a + (b - a) * s / length
            poses.append((p[0], p[1], heading))
    return np.array(poses)


def run(map_name: str, seeds: int, max_particles: int, data: Path, extra: dict | None = None) -> list[float | None]:
    from gaitstack import GridMap
    from gaitstack_localization.amcl_localizer import AMCLLocalizer, AMCLLocalizerParams
    from gaitstack_localization.grid_scan import grid_scan
    from gaitstack_planner_rrt.occupancy_map_terrain import scaled_map

    path, scale, start, goal = ROUTES[map_name]
    grid = scaled_map(str(data / path), scale)
    grid_map = GridMap(grid.data >= 50, (grid.data >= 0) & (grid.data < 50), float(grid.resolution), grid.origin[:2])
    poses = route_poses(grid, start, goal)
    angles = np.linspace(-math.radians(135), math.radians(135), 1081)
    every = 4  # a scan every 0.4 m / 0.1 m ... every 0.25 s at 0.4 m/s
    scans = {
        k: grid_scan(grid_map.occupied, grid_map.resolution, poses[k], angles, 30.0, grid_map.origin)
        for k in range(0, len(poses), every)
    }
    travel = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(poses[:, :2], axis=0).T))])
    out = []
    for seed in range(seeds):
        rng = np.random.default_rng(100 + seed)
        params = AMCLLocalizerParams(
            global_localization=True, max_particles=max_particles, sensor="lidar", **(extra or {})
        )
        localizer = AMCLLocalizer(params)
        context = types.SimpleNamespace(rng=lambda stream, s=seed: np.random.default_rng(s))
        state = lambda k: types.SimpleNamespace(  # noqa: E731
            t=0.25 * k / every,
            base_pos=np.array([poses[k, 0], poses[k, 1], 0.3]),
            rpy=np.array([0.0, 0.0, poses[k, 2]]),
        )
        localizer.reset(context, state(0), grid_map)
        errors = []
        for k in range(every, len(poses), every):
            ranges = scans[k] + rng.normal(0, 0.01, len(angles))
            localizer.update(
                state(k),
                {
                    "lidar": {
                        "ranges": ranges,
                        "angles": angles,
                        "t": np.array(0.25 * k / every),
                        "range_max": np.array(30.0),
                    }
                },
            )
            errors.append((travel[k], math.hypot(*(localizer.estimate()[:2] - poses[k, :2]))))
        err = np.array(errors)
        bad = np.flatnonzero(err[:, 1] > 0.25)
        settled = None if len(bad) and bad[-1] == len(err) - 1 else (err[bad[-1] + 1, 0] if len(bad) else err[0, 0])
        out.append(None if settled is None else float(settled))
        print(
            map_name,
            max_particles,
            seed,
            "converged after",
            settled,
            "m; final error",
            round(err[-1, 1], 3),
            flush=True,
        )
    return out


def main() -> None:
    from gaitstack import data_dir
    from threadpoolctl import threadpool_limits

    threadpool_limits(1)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--max-particles", type=int, nargs="+", default=[2000, 5000])
    parser.add_argument("--out", type=Path, default=Path("results/localization"))
    parser.add_argument("--maps", nargs="+", default=list(ROUTES), choices=list(ROUTES))
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE", help="an amcl parameter (repeat)")
    args = parser.parse_args()
    data = data_dir()
    results = {}
    lines = [
        "| map | max particles | converged within 5 m | travel to converge [m] median / max | not converged |",
        "|---|---|---|---|---|",
    ]
    extra = {k: json.loads(v) for k, v in (item.split("=", 1) for item in args.param)}
    for name in args.maps:
        for n in args.max_particles:
            travel = run(name, args.seeds, n, data, extra)
            done = [t for t in travel if t is not None]
            results[f"{name}/{n}"] = travel
            lines.append(
                f"| {name} | {n} | {sum(t <= 5.0 for t in done)} of {len(travel)} | "
                f"{np.median(done) if done else float('nan'):.2f} / {max(done) if done else float('nan'):.2f} | {len(travel) - len(done)} |"
            )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "global_localization.json").write_text(json.dumps(results, indent=1))
    (args.out / "global_localization.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
