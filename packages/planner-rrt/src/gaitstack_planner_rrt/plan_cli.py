"""``gaitstack plan MAP.yaml --start X,Y --goal X,Y``: plan once, write the path and a picture."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from gaitstack import GaitstackError


def _point(text: str, option: str) -> np.ndarray:
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise GaitstackError(
            f"expected X,Y in metres, got '{text}'", where=option, fix=f"For example {option} 1.5,-0.5"
        ) from None
    if not (np.isfinite(x) and np.isfinite(y)):
        raise GaitstackError(f"expected finite X,Y in metres, got '{text}'", where=option)
    return np.array([x, y])


def _positive(value: float, option: str, *, zero_ok: bool = False) -> float:
    if not (np.isfinite(value) and (value >= 0 if zero_ok else value > 0)):
        raise GaitstackError(
            f"expected a finite {'non-negative' if zero_ok else 'positive'} number, got {value}", where=option
        )
    return value


def add_plan_command(app: typer.Typer) -> None:
    @app.command("plan")
    def plan(
        map_yaml: Annotated[Path, typer.Argument(help="map_server YAML")],
        start: Annotated[str, typer.Option("--start", help="start X,Y [m]")],
        goal: Annotated[str, typer.Option("--goal", help="goal X,Y [m]")],
        planner: Annotated[
            str,
            typer.Option(
                help="rrt, rrt-connect, rrt-star, or OMPL's ompl-rrt-connect, ompl-rrt, ompl-rrt-star, ompl-prm"
            ),
        ] = "rrt-connect",
        radius: Annotated[float, typer.Option(help="robot radius for inflation [m]")] = 0.2,
        scale: Annotated[float, typer.Option(help="map scale")] = 1.0,
        seed: Annotated[int, typer.Option(help="RNG seed")] = 0,
        out: Annotated[Path | None, typer.Option(help="output folder (default plan-<planner>/)")] = None,
    ) -> None:
        """Plan a path on an occupancy map; writes path.json and plan.png."""
        from gaitstack import get_registry

        from gaitstack_planner_rrt.occupancy_map_terrain import scaled_map
        from gaitstack_planner_rrt.plan_plot import plot_plan

        spec = get_registry().get("planners", planner, where="--planner")
        _positive(scale, "--scale")
        _positive(radius, "--radius", zero_ok=True)
        s, g = _point(start, "--start"), _point(goal, "--goal")
        grid = scaled_map(str(map_yaml), scale).inflate(radius)
        result = spec.factory(spec.params()).plan(
            grid, grid.grid.world_to_grid(s), grid.grid.world_to_grid(g), np.random.default_rng(seed)
        )
        folder = out or Path(f"plan-{planner}")
        folder.mkdir(parents=True, exist_ok=True)
        world = grid.grid.grid_to_world(result.path)
        record = {
            "map": str(map_yaml),
            "planner": planner,
            "start": s.tolist(),
            "goal": g.tolist(),
            "robot_radius": radius,
            "path": world.tolist(),
            "length_m": float(np.linalg.norm(np.diff(world, axis=0), axis=1).sum()),
            "nodes": result.nodes,
            "time_s": result.time_s,
            "time_to_first_path_s": result.time_to_first_path_s,
        }
        (folder / "path.json").write_text(json.dumps(record, indent=2) + "\n")
        plot_plan(grid, result, folder / "plan.png", start=s, goal=g, title=f"{planner} on {map_yaml.name}")
        typer.echo(
            f"path: {len(world)} waypoints, {record['length_m']:.2f} m, {result.time_s * 1e3:.1f} ms -> {folder}/"
        )
