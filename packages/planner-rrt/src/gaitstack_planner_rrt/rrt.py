"""RRT (LaValle 1998) with the classic loop parameters, goal bias and shortcut smoothing."""

from __future__ import annotations

import math
import time

import numpy as np

from gaitstack_planner_rrt.nearest_neighbors import NearestNeighbors
from gaitstack_planner_rrt.occupancy_grid import InflatedGrid
from gaitstack_planner_rrt.planning_result import PlanResult, trace
from gaitstack_planner_rrt.rrt_params import RRTParams, check_query, no_path
from gaitstack_planner_rrt.smoothing import smooth_path


def sample_free(grid: InflatedGrid, rng: np.random.Generator) -> np.ndarray:
    """A uniform sample of the free space [cells]: a random free cell, a uniform point inside it.

    Maps are often mostly unknown or blocked (the TurtleBot3 world is 95 % unknown), so sampling the
    free cells instead of the whole rectangle wastes no samples outside the reachable area.
    """
    return grid.free_cell(rng.integers(len(grid.free_index))) + rng.random(2)


def sample_free_many(grid: InflatedGrid, rng: np.random.Generator, k: int) -> np.ndarray:
    """k samples (k, 2) [cells] of the free space at once, drawn as ``sample_free`` draws one."""
    row, col = np.divmod(grid.free_index[rng.integers(len(grid.free_index), size=k)], grid.blocked.shape[1])
    return np.column_stack([col, row]) + rng.random((k, 2))


def steer_many(a: np.ndarray, b: np.ndarray, step: float) -> np.ndarray:
    """``steer`` for k pairs of points (k, 2): b[i] where it is within ``step`` of a[i], else the point
    ``step`` along a[i] -> b[i]."""
    d = b - a
    n = np.hypot(d[:, 0], d[:, 1])
    scale = np.minimum(1.0, step / np.maximum(n, 1e-12))
    return a + d * scale[:, None]


def steer(a: np.ndarray, b: np.ndarray, step: float) -> np.ndarray:
    d = b - a
    n = math.hypot(d[0], d[1])
    return b.copy() if n <= step else a + d * (step / n)


class RRT:
    name = "rrt"

    def __init__(self, params: RRTParams | None = None) -> None:
        self.params = params or RRTParams()

    def plan(self, grid: InflatedGrid, start: np.ndarray, goal: np.ndarray, rng: np.random.Generator) -> PlanResult:
        p = self.params
        start, goal = np.asarray(start, float), np.asarray(goal, float)
        check_query(grid, start, goal)
        t0 = time.perf_counter()
        nn = NearestNeighbors()
        parents = [-1]
        nn.add(start)
        edges = []
        iterations = 0
        if grid.segment_free(start, goal, p.check_step):
            parents.append(0)
            nn.add(goal)
            leaf = 1
        else:
            leaf = -1
        for _ in range(p.max_loops if leaf < 0 else 0):
            for _ in range(p.samples_per_loop):
                iterations += 1
                target = goal if rng.random() < p.goal_bias else sample_free(grid, rng)
                near = nn.nearest(target)
                new = steer(nn.points[near], target, p.step_length)
                if not grid.segment_free(nn.points[near], new, p.check_step):
                    continue
                idx = nn.add(new)
                parents.append(near)
                edges.append((nn.points[near].copy(), new))
                if np.linalg.norm(goal - new) <= p.step_length and grid.segment_free(new, goal, p.check_step):
                    nn.add(goal)
                    parents.append(idx)
                    edges.append((new, goal))
                    leaf = nn.n - 1
                    break
            if leaf >= 0:
                break
        if leaf < 0:
            raise no_path(self.name, p)
        first = time.perf_counter() - t0
        raw = trace(np.array(parents), nn.points, leaf)
        path = smooth_path(raw, grid, p.check_step, rng, p.smoothing_iterations) if p.smooth else raw
        return PlanResult(
            path, raw, np.array(edges).reshape(-1, 2, 2), self.name, nn.n, first, time.perf_counter() - t0, iterations
        )
