"""RRT* (Karaman and Frazzoli 2011), anytime: keeps improving the path until the time budget ends.

Near-neighbour radius ``r_n = min(gamma sqrt(log n / n), step_length)`` [cells]; a new node takes
the cheapest collision-free parent within r_n, then rewires the neighbours through itself when
that shortens them, and the cost change flows down to the rewired node's descendants, so every
node's cost is its true path length from the start and the returned path never gets longer as
the search goes on. The goal is connected whenever a node lands within ``step_length`` of it.
"""

from __future__ import annotations

import time

import numpy as np
from pydantic import Field

from gaitstack_planner_rrt.nearest_neighbors import NearestNeighbors
from gaitstack_planner_rrt.occupancy_grid import InflatedGrid
from gaitstack_planner_rrt.planning_result import PlanResult, trace
from gaitstack_planner_rrt.rrt import sample_free, steer
from gaitstack_planner_rrt.rrt_params import RRTParams, check_query, no_path
from gaitstack_planner_rrt.smoothing import smooth_path


class RRTStarParams(RRTParams):
    time_budget: float = Field(0.5, gt=0, description="wall-clock budget [s]; the best path so far is returned")
    gamma: float = Field(60.0, gt=0, description="near-radius constant [cells]")


class RRTStar:
    name = "rrt-star"

    def __init__(self, params: RRTStarParams | None = None) -> None:
        self.params = params or RRTStarParams()

    def plan(self, grid: InflatedGrid, start: np.ndarray, goal: np.ndarray, rng: np.random.Generator) -> PlanResult:
        p = self.params
        start, goal = np.asarray(start, float), np.asarray(goal, float)
        check_query(grid, start, goal)
        t0 = time.perf_counter()
        nn = NearestNeighbors()
        nn.add(start)
        parents, cost = [-1], [0.0]
        children: list[list[int]] = [[]]
        goal_parent, goal_cost = -1, np.inf
        first = None
        iterations = 0
        if grid.segment_free(start, goal, p.check_step):
            goal_parent, goal_cost, first = 0, float(np.linalg.norm(goal - start)), 0.0
        budget = p.samples_per_loop * p.max_loops
        # anytime: improve until the time budget ends, but never stop before a first path (up to the budget
        # of samples), so a hard query is not failed for want of time
        while (
            goal_parent != 0 and iterations < budget and (goal_parent < 0 or time.perf_counter() - t0 < p.time_budget)
        ):
            iterations += 1
            target = goal if rng.random() < p.goal_bias else sample_free(grid, rng)
            near = nn.nearest(target)
            new = steer(nn.points[near], target, p.step_length)
            if not grid.segment_free(nn.points[near], new, p.check_step):
                continue
            n = nn.n
            radius = min(p.gamma * np.sqrt(np.log(n + 1) / (n + 1)), p.step_length)
            neighbours = nn.within(new, radius)
            best, best_cost = near, cost[near] + float(np.linalg.norm(new - nn.points[near]))
            for j in neighbours:
                c = cost[j] + float(np.linalg.norm(new - nn.points[j]))
                if c < best_cost and grid.segment_free(nn.points[j], new, p.check_step):
                    best, best_cost = int(j), c
            idx = nn.add(new)
            parents.append(best)
            cost.append(best_cost)
            children.append([])
            children[best].append(idx)
            for j in neighbours:
                j = int(j)
                c = best_cost + float(np.linalg.norm(nn.points[j] - new))
                if c < cost[j] and grid.segment_free(new, nn.points[j], p.check_step):
                    children[parents[j]].remove(j)
                    children[idx].append(j)
                    parents[j] = idx
                    _shift_costs(children, cost, j, c - cost[j])
            if goal_parent > 0:  # the goal's parent may have been shortened by the rewiring
                goal_cost = cost[goal_parent] + float(np.linalg.norm(goal - nn.points[goal_parent]))
            d_goal = float(np.linalg.norm(goal - new))
            if (
                d_goal <= p.step_length
                and best_cost + d_goal < goal_cost
                and grid.segment_free(new, goal, p.check_step)
            ):
                goal_parent, goal_cost = idx, best_cost + d_goal
                if first is None:
                    first = time.perf_counter() - t0
        if goal_parent < 0:
            raise no_path(self.name, p, extra=f", time_budget {p.time_budget} s")
        points = np.vstack([nn.points[: nn.n], goal])
        parents_all = np.array(parents + [goal_parent])
        raw = trace(parents_all, points, len(points) - 1)
        edges = np.array([(nn.points[parents[i]], nn.points[i]) for i in range(1, nn.n)]).reshape(-1, 2, 2)
        path = smooth_path(raw, grid, p.check_step, rng, p.smoothing_iterations) if p.smooth else raw
        return PlanResult(
            path,
            raw,
            edges,
            self.name,
            nn.n,
            first or 0.0,
            time.perf_counter() - t0,
            iterations,
            {"raw_cost_cells": goal_cost},
        )


def _shift_costs(children: list[list[int]], cost: list[float], root: int, delta: float) -> None:
    """Add ``delta`` [cells] to the cost of ``root`` and of every node below it in the tree."""
    stack = [root]
    while stack:
        node = stack.pop()
        cost[node] += delta
        stack.extend(children[node])
