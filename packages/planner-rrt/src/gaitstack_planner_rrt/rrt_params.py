"""Parameters shared by the RRT family (lengths in grid cells of the inflated map)."""

from __future__ import annotations

import numpy as np
from gaitstack import Params
from pydantic import Field

from gaitstack_planner_rrt.occupancy_grid import InflatedGrid
from gaitstack_planner_rrt.planning_result import PlanningError


class RRTParams(Params):
    samples_per_loop: int = Field(50, ge=1, description="samples drawn per loop")
    step_length: float = Field(10.0, gt=0, description="extension step [cells]")
    check_step: float = Field(0.5, gt=0, le=1.0, description="collision-check spacing along a segment [cells]")
    max_loops: int = Field(
        1000,
        ge=1,
        description="loops before giving up (budget = samples_per_loop x max_loops); the classic 100 "
        "gives up in maze-like maps (2 of the 80 benchmark queries)",
    )
    goal_bias: float = Field(0.05, ge=0, le=1, description="probability that a sample is the goal")
    smooth: bool = Field(True, description="shortcut-smooth the path (every new segment re-validated)")
    smoothing_iterations: int = Field(200, ge=0, description="random shortcut attempts")


def check_query(grid: InflatedGrid, start: np.ndarray, goal: np.ndarray) -> None:
    """Clear errors for a start or goal outside the map or inside an (inflated) obstacle."""
    for name, point in (("start", start), ("goal", goal)):
        world = grid.grid.grid_to_world(point)
        if not grid.grid.contains(point):
            w, h = grid.grid.size_m
            raise PlanningError(
                f"{name} ({world[0]:.2f}, {world[1]:.2f}) m lies outside the map",
                where=name,
                fix=f"The map spans x from {grid.grid.origin[0]:.2f} to {grid.grid.origin[0] + w:.2f} m "
                f"and y from {grid.grid.origin[1]:.2f} to {grid.grid.origin[1] + h:.2f} m (yaw 0)",
            )
        if not grid.is_free_uv(point):
            raise PlanningError(
                f"{name} ({world[0]:.2f}, {world[1]:.2f}) m lies inside an obstacle or within the robot radius "
                f"({grid.radius:.2f} m) of one",
                where=name,
                fix="Move it into free space or reduce robot_radius",
            )


def no_path(name: str, params: RRTParams, extra: str = "") -> PlanningError:
    return PlanningError(
        f"{name} found no path within {params.max_loops} loops of {params.samples_per_loop} samples "
        f"(step_length {params.step_length} cells, check_step {params.check_step} cells{extra})",
        where="planner",
        fix="Raise max_loops or samples_per_loop, shorten step_length for narrow passages, or check that the "
        "goal is reachable on the inflated map",
    )
