"""RRT-Connect (Kuffner and LaValle 2000): two trees, extend one, greedily connect the other."""

from __future__ import annotations

import time

import numpy as np

from gaitstack_planner_rrt.nearest_neighbors import NearestNeighbors
from gaitstack_planner_rrt.occupancy_grid import InflatedGrid
from gaitstack_planner_rrt.planning_result import PlanResult, trace
from gaitstack_planner_rrt.rrt import sample_free, steer
from gaitstack_planner_rrt.rrt_params import RRTParams, check_query, no_path
from gaitstack_planner_rrt.smoothing import smooth_path


class _Tree:
    def __init__(self, root: np.ndarray) -> None:
        self.nn = NearestNeighbors()
        self.nn.add(root)
        self.parents = [-1]

    def add(self, point: np.ndarray, parent: int) -> int:
        self.parents.append(parent)
        return self.nn.add(point)


class RRTConnect:
    name = "rrt-connect"

    def __init__(self, params: RRTParams | None = None) -> None:
        self.params = params or RRTParams()

    def _extend(self, tree: _Tree, target: np.ndarray, grid: InflatedGrid, edges: list) -> tuple[str, int]:
        p = self.params
        near = tree.nn.nearest(target)
        a = tree.nn.points[near].copy()
        new = steer(a, target, p.step_length)
        if not grid.segment_free(a, new, p.check_step):
            return "trapped", -1
        idx = tree.add(new, near)
        edges.append((a, new))
        return ("reached" if new[0] == target[0] and new[1] == target[1] else "advanced"), idx

    def plan(self, grid: InflatedGrid, start: np.ndarray, goal: np.ndarray, rng: np.random.Generator) -> PlanResult:
        p = self.params
        start, goal = np.asarray(start, float), np.asarray(goal, float)
        check_query(grid, start, goal)
        t0 = time.perf_counter()
        a, b = _Tree(start), _Tree(goal)
        edges: list = []
        iterations = 0
        joint = None
        if grid.segment_free(start, goal, p.check_step):
            joint = (0, 0)
        for _ in range(p.samples_per_loop * p.max_loops if joint is None else 0):
            iterations += 1
            target = b.nn.points[0] if rng.random() < p.goal_bias else sample_free(grid, rng)
            status, new = self._extend(a, target, grid, edges)
            if status != "trapped":
                point = a.nn.points[new].copy()
                status_b = "advanced"
                while status_b == "advanced":
                    status_b, reached = self._extend(b, point, grid, edges)
                if status_b == "reached":
                    joint = (new, reached)
                    break
            a, b = b, a
        if joint is None:
            raise no_path(self.name, p)
        first = time.perf_counter() - t0
        if iterations == 0:  # start sees the goal directly
            raw = np.array([start, goal])
        else:
            path_a = trace(np.array(a.parents), a.nn.points, joint[0])
            path_b = trace(np.array(b.parents), b.nn.points, joint[1])
            raw = np.vstack([path_a, path_b[::-1][1:]])  # the joint node is in both trees: keep it once
            if not np.allclose(raw[0], start):  # tree a is the goal tree
                raw = raw[::-1]
        path = smooth_path(raw, grid, p.check_step, rng, p.smoothing_iterations) if p.smooth else raw
        return PlanResult(
            path,
            raw,
            np.array(edges).reshape(-1, 2, 2),
            self.name,
            a.nn.n + b.nn.n,
            first,
            time.perf_counter() - t0,
            iterations,
        )
