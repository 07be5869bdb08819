"""``navigate``: plan on the map, follow the path with a local planner, reach the goal.

At reset the global planner plans from the robot's position to ``goal`` on the map inflated by
``robot_radius``; every ``follower.period`` the follower turns the path into a (v, yaw rate)
command. When the follower finds the way blocked ``replan_after`` times in a row, the task plans
again from where the robot is. Success: within ``tolerance`` of the goal, no fall, and no robot geom
ever touched an ``occupancy-map`` wall.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
from gaitstack import Params, RobotState, Task, VelocityCommand, component_ref
from gaitstack import Path as GaitPath
from pydantic import Field

from gaitstack_planner_rrt.occupancy_map_terrain import MapFile, scaled_map
from gaitstack_planner_rrt.planning_result import PlanningError

PlannerRef = component_ref("planners")
FollowerRef = component_ref("followers")


class NavigateParams(Params):
    map: MapFile = Field(..., description="map_server YAML (the same as the occupancy-map terrain's)")
    scale: float = Field(1.0, gt=0, description="map scale, as the terrain's [-]")
    goal: tuple[float, float] = Field(..., description="goal (x, y) in world [m]")
    tolerance: float = Field(0.3, gt=0, description="goal reached within this distance [m]")
    robot_radius: float = Field(0.35, ge=0, description="inflation radius of the map for collision checks [m]")
    path_margin: float = Field(
        0.2,
        ge=0,
        description="extra inflation for the global planner only [m]: the path "
        "keeps this clearance, so the follower is not pinned against the inflated edge",
    )
    unknown_is_obstacle: bool = Field(True, description="unknown cells block the planner")
    planner: PlannerRef = Field(
        default_factory=lambda: PlannerRef.of("rrt-connect"), description="registered planner and its params"
    )
    follower: FollowerRef = Field(
        default_factory=lambda: FollowerRef.of("dwa"), description="registered follower and its params"
    )
    duration: float = Field(60.0, gt=0, description="time limit [s]")
    stand_time: float = Field(1.0, ge=0, description="zero command before moving [s]")
    replan_after: int = Field(5, ge=1, description="blocked follower steps in a row before re-planning")
    seed: int | None = Field(
        None,
        ge=0,
        description="planner RNG seed; default: derived from the manifest's seed (ControlContext.rng('planner'))",
    )


class Navigate(Task):
    def __init__(self, params: NavigateParams) -> None:
        self.params = params
        self.duration = params.duration
        self.planner = params.planner.build()
        self.follower = params.follower.build()
        grid = scaled_map(params.map, params.scale)
        self.grid = grid.inflate(params.robot_radius, params.unknown_is_obstacle)
        self.plan_grid = grid.inflate(params.robot_radius + params.path_margin, params.unknown_is_obstacle)
        self.goal = np.asarray(params.goal, dtype=float)

    def reset(self, context: Any, state: RobotState) -> None:
        self._rng = np.random.default_rng(self.params.seed) if self.params.seed is not None else context.rng("planner")
        self._t0 = state.t
        self.start = state.base_pos[:2].copy()
        self.plans = []
        self._plan_from(self.start)
        self._v, self._w = 0.0, 0.0
        self._next_step = state.t + self.params.stand_time
        self._blocked = 0
        self.replans = 0
        self.follower_times: list[float] = []
        self.reached_at: float | None = None
        self._wall_features = [i for i, (name, _) in enumerate(context.world.terrains) if name == "occupancy-map"]

    def _plan_from(self, xy: np.ndarray) -> None:
        g = self.grid.grid
        start, goal = g.world_to_grid(xy), g.world_to_grid(self.goal)
        # plan with the extra margin; where start or goal sit inside the margin, fall back to the bare radius
        grid = self.plan_grid if self.plan_grid.is_free_uv(start) and self.plan_grid.is_free_uv(goal) else self.grid
        result = self.planner.plan(grid, start, goal, self._rng)
        self.plans.append(result)
        self.path = GaitPath(g.grid_to_world(result.path))

    def command(self, state: RobotState) -> VelocityCommand:
        if state.t < self._next_step or self.reached_at is not None:
            return VelocityCommand(
                self._v if self.reached_at is None else 0.0, 0.0, self._w if self.reached_at is None else 0.0
            )
        self._next_step = state.t + self.follower.params.period
        pose = np.array([state.base_pos[0], state.base_pos[1], state.rpy[2]])
        start = time.perf_counter()
        step = self.follower.step(self.grid, pose, self._v, self._w, self.path.points)
        self.follower_times.append(time.perf_counter() - start)
        if step.blocked:
            self._blocked += 1
            self._v, self._w = 0.0, 0.0
            if self._blocked >= self.params.replan_after:
                self._blocked = 0
                try:
                    self._plan_from(state.base_pos[:2])
                    self.replans += 1
                except PlanningError:
                    pass  # keep trying on later steps; the run ends at the time limit
        else:
            self._blocked = 0
            self._v, self._w = step.v, step.w
        return VelocityCommand(self._v, 0.0, self._w)

    def done(self, state: RobotState) -> bool:
        if np.linalg.norm(state.base_pos[:2] - self.goal) <= self.params.tolerance:
            self.reached_at = state.t
            return True
        return False

    def evaluate(self, recording: Any, fell: bool, metrics: dict[str, Any]) -> dict[str, Any]:
        walked = recording.base_pos[:, :2]
        final_distance = float(np.linalg.norm(walked[-1] - self.goal))
        contacts = recording.terrain_contact[:, self._wall_features] if self._wall_features else np.zeros((1, 0))
        touched = bool(contacts.any())
        times = np.array(self.follower_times) * 1e3
        first = self.plans[0]
        clearance = self.grid.clearance_uv(self.grid.grid.world_to_grid(walked))
        return {
            "success": bool(final_distance <= self.params.tolerance and not touched and not fell),
            "reached_goal": final_distance <= self.params.tolerance,
            "final_distance_m": final_distance,
            "touched_wall": touched,
            "wall_contact_ticks": int(contacts.any(axis=1).sum()) if contacts.size else 0,
            "time_to_goal_s": (self.reached_at - self._t0) if self.reached_at is not None else None,
            "planned_length_m": float(GaitPath(self.grid.grid.grid_to_world(first.path)).length),
            "walked_length_m": float(np.linalg.norm(np.diff(walked, axis=0), axis=1).sum()),
            "min_clearance_walked_m": float(clearance.min()),
            "planner": first.planner,
            "planning_time_s": first.time_s,
            "replans": self.replans,
            "follower_step_ms": {
                "median": float(np.median(times)) if len(times) else None,
                "p95": float(np.percentile(times, 95)) if len(times) else None,
                "max": float(times.max()) if len(times) else None,
            },
        }

    def write_plots(self, recording: Any, run_dir: Path) -> dict[str, Path]:
        from gaitstack_planner_rrt.plan_plot import plot_plan

        path = plot_plan(
            self.plan_grid,
            self.plans[0],
            run_dir / "navigation.png",
            walked=recording.base_pos[:, :2],
            start=self.start,
            goal=self.goal,
            title=f"navigate: {self.plans[0].planner} + follower",
        )
        return {"navigation": path}
