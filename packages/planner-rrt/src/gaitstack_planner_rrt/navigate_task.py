"""``navigate``: plan on the map, follow the path with a local planner, reach the goal.

At reset the global planner plans from the robot's position to ``goal`` on the map inflated by
``robot_radius``; every ``follower.period`` the follower turns the path into a (v, yaw rate)
command. When the follower finds the way blocked ``replan_after`` times in a row, the task plans
again from where the robot is. Success: within ``tolerance`` of the goal, no fall, and no robot geom
ever touched an ``occupancy-map`` wall.

Where the robot is: its true pose by default; with ``localizer`` (a registered localiser, e.g.
gaitstack-localization's ``amcl`` on a ``lidar-2d`` scan) the planner, the follower and the goal
test act on the localiser's estimate, updated every control tick, and the run is scored on the
truth. Then metrics.json gains ``localization`` (position and yaw error along the run, and for a
global start or a kidnap event the travel until the error stays below ``converged_error``), the
run folder ``localization.png`` (map, particle clouds, true and estimated paths, error over time).
With ``localize_first`` the robot first turns on the spot, up to that many seconds, until a
localiser that can tell (``converged()``) has converged, and plans from the estimate then.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Literal

import numpy as np
from gaitstack import GridMap, Params, RobotState, Task, VelocityCommand, component_ref
from gaitstack import Path as GaitPath
from pydantic import Field

from gaitstack_planner_rrt.occupancy_map_terrain import MapFile, scaled_map
from gaitstack_planner_rrt.planning_result import PlanningError

PlannerRef = component_ref("planners")
FollowerRef = component_ref("followers")
LocalizerRef = component_ref("localizers")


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
    localizer: LocalizerRef | None = Field(
        None, description="registered localiser whose estimate drives the robot; none: the true pose"
    )
    drive_on: Literal["estimate", "truth"] = Field(
        "estimate",
        description="what the planner, follower and goal test act on when a localiser runs: its estimate, or "
        "the true pose with the localiser only scored (shadow mode; the follower has no live obstacle layer, so "
        "a robot driven on a lost estimate walks into walls)",
    )
    localize_first: float = Field(
        0.0, ge=0, description="turn on the spot up to this long until the localiser has converged [s]"
    )
    localize_turn_rate: float = Field(0.6, gt=0, description="yaw rate while localising first [rad/s]")
    converged_error: float = Field(0.25, gt=0, description="position error counted as localised [m]")
    stop_tolerance: float | None = Field(
        None,
        gt=0,
        description="the robot stops when its pose is this close to the goal [m]; default: tolerance, or half "
        "of it when a localiser's estimate drives (the run is judged on the truth, within tolerance)",
    )


class Navigate(Task):
    def __init__(self, params: NavigateParams) -> None:
        self.params = params
        self.duration = params.duration
        self.planner = params.planner.build()
        self.follower = params.follower.build()
        self.localizer = params.localizer.build() if params.localizer is not None else None
        grid = scaled_map(params.map, params.scale)
        self.map = grid
        self.grid = grid.inflate(params.robot_radius, params.unknown_is_obstacle)
        self.plan_grid = grid.inflate(params.robot_radius + params.path_margin, params.unknown_is_obstacle)
        self.goal = np.asarray(params.goal, dtype=float)

    def reset(self, context: Any, state: RobotState) -> None:
        self._rng = np.random.default_rng(self.params.seed) if self.params.seed is not None else context.rng("planner")
        self._t0 = state.t
        self.context = context
        self.track: list[tuple[float, float, float, float, float, float, float]] = []  # t, true x y yaw, est x y yaw
        if self.localizer is not None:
            self.localizer.reset(context, state, grid_map_of(self.map))
        self.plans = []
        self._localizing = self.localizer is not None and self.params.localize_first > 0
        if not self._localizing:
            self.start = self._pose(state)[:2].copy()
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

    def _pose(self, state: RobotState) -> np.ndarray:
        """(x, y, yaw) the robot acts on: the localiser's estimate, or the truth without one."""
        if self.localizer is not None and self.params.drive_on == "estimate":
            return np.asarray(self.localizer.estimate(), float)
        return np.array([state.base_pos[0], state.base_pos[1], state.rpy[2]])

    def command(self, state: RobotState) -> VelocityCommand:
        if self.localizer is not None:
            self.localizer.update(state, self.context.sensors)
        if self._localizing and state.t >= self._next_step:
            converged = getattr(self.localizer, "converged", lambda: True)()
            if converged or state.t - self._t0 >= self.params.stand_time + self.params.localize_first:
                self._localizing = False
                self.start = self._pose(state)[:2].copy()
                self._plan_from(self.start)
                self._v, self._w = 0.0, 0.0
            else:
                self._v, self._w = 0.0, self.params.localize_turn_rate
        if self._localizing or state.t < self._next_step or self.reached_at is not None:
            return VelocityCommand(
                self._v if self.reached_at is None else 0.0, 0.0, self._w if self.reached_at is None else 0.0
            )
        self._next_step = state.t + self.follower.params.period
        truth = np.array([state.base_pos[0], state.base_pos[1], state.rpy[2]])
        pose = truth
        if self.localizer is not None:
            estimate = np.asarray(self.localizer.estimate(), float)
            self.track.append((state.t, *truth, *estimate))
            if self.params.drive_on == "estimate":
                pose = estimate
        start = time.perf_counter()
        step = self.follower.step(self.grid, pose, self._v, self._w, self.path.points)
        self.follower_times.append(time.perf_counter() - start)
        if step.blocked:
            self._blocked += 1
            self._v, self._w = 0.0, 0.0
            if self._blocked >= self.params.replan_after:
                self._blocked = 0
                try:
                    self._plan_from(pose[:2])
                    self.replans += 1
                except PlanningError:
                    pass  # keep trying on later steps; the run ends at the time limit
        else:
            self._blocked = 0
            self._v, self._w = step.v, step.w
        return VelocityCommand(self._v, 0.0, self._w)

    def done(self, state: RobotState) -> bool:
        if self._localizing or not self.plans:
            return False
        on_estimate = self.localizer is not None and self.params.drive_on == "estimate"
        stop = self.params.stop_tolerance or self.params.tolerance * (0.5 if on_estimate else 1.0)
        if np.linalg.norm(self._pose(state)[:2] - self.goal) <= stop:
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
        out = {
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
        if self.localizer is not None:
            out["localization"] = self._localization_metrics()
        return out

    def _localization_metrics(self) -> dict[str, Any]:
        from gaitstack_planner_rrt.localization_track import track_metrics

        own = getattr(self.localizer, "metrics", dict)()
        found = track_metrics(
            np.array(self.track).reshape(-1, 7), self.params.converged_error, own.get("kidnapped_at_s")
        )
        found.update(own)
        return found

    def write_plots(self, recording: Any, run_dir: Path) -> dict[str, Path]:
        from gaitstack_planner_rrt.plan_plot import plot_plan

        if not self.plans:
            return {}
        path = plot_plan(
            self.plan_grid,
            self.plans[0],
            run_dir / "navigation.png",
            walked=recording.base_pos[:, :2],
            start=self.start,
            goal=self.goal,
            title=f"navigate: {self.plans[0].planner} + follower",
        )
        out = {"navigation": path}
        if self.localizer is not None and self.track:
            from gaitstack_planner_rrt.localization_track import plot_localization

            out["localization"] = plot_localization(
                self.plan_grid,
                np.array(self.track),
                getattr(self.localizer, "snapshots", []),
                run_dir / "localization.png",
                goal=self.goal,
            )
        return out


def grid_map_of(grid) -> GridMap:
    """The :class:`gaitstack.GridMap` of an axis-aligned occupancy grid (ROS values: >= 50 occupied,
    0-49 free, -1 unknown)."""
    if abs(grid.origin[2]) > 1e-9:
        from gaitstack import GaitstackError

        raise GaitstackError(
            f"the map's origin is rotated ({grid.origin[2]:.3f} rad); localisation needs an axis-aligned map",
            where=grid.source or "task.params.map",
            fix="Set the map YAML's origin yaw to 0",
        )
    return GridMap(grid.data >= 50, (grid.data >= 0) & (grid.data < 50), float(grid.resolution), grid.origin[:2])
