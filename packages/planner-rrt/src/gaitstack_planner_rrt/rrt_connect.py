"""RRT-Connect (Kuffner and LaValle 2000): two trees, extend one, greedily connect the other, with the
samples after the first few taken in batches, so that each round is a few numpy calls instead of a
Python loop per sample.

The first ``classic_samples`` samples go one at a time, the classic way (an easy query is done in a
few dozen, ~0.1 ms each). Then each round draws a batch of samples (``first_batch``, doubling every
round up to ``batch_size``; the other tree's root with probability ``goal_bias``) and extends the active
tree toward each from its nearest node, by ``step_length`` at most: one batched nearest-neighbour query,
one table of edge checks, the free edges added at once. The other tree then *connects* toward each new
node, from its nearest node along the straight ray, all rays checked in one table: a ray that runs free
to its new node joins the trees, the others leave nodes every ``step_length`` as far as they run free
(each of those edges checked at its own samples too), what the classic connect's repeated extensions
add. The trees swap roles every round; the classic connect looks up the nearest node again after each
step, the ray keeps going from the first.

Within a round the samples extend the tree as it was at the round's start; in exchange a round of 128
samples costs about what 8 classic samples do (the long tail on maze-like maps is thousands of samples:
BENCHMARKS.md, issue 21). Hand-written because no maintained Python package plans on a numpy grid in
batches (OMPL, registered as ``ompl-rrt-connect``, is the compiled alternative).
"""

from __future__ import annotations

import time

import numpy as np
from pydantic import Field

from gaitstack_planner_rrt.nearest_neighbors import NearestNeighbors
from gaitstack_planner_rrt.occupancy_grid import InflatedGrid, segment_lengths
from gaitstack_planner_rrt.planning_result import PlanResult, trace
from gaitstack_planner_rrt.rrt import sample_free, sample_free_many, steer, steer_many
from gaitstack_planner_rrt.rrt_params import RRTParams, check_query, no_path
from gaitstack_planner_rrt.smoothing import smooth_path


class RRTConnectParams(RRTParams):
    batch_size: int = Field(
        128,
        ge=1,
        description="most samples extended together in one vectorised round (1 = the classic one-at-a-time "
        "loop); the budget stays samples_per_loop x max_loops samples",
    )
    classic_samples: int = Field(
        32,
        ge=0,
        description="samples taken one at a time first, the classic way (~0.1 ms each: an easy query is done "
        "before a batched round, ~1 ms, would pay off)",
    )
    first_batch: int = Field(
        8,
        ge=1,
        description="samples in the first round; each round doubles it up to batch_size (an easy query is "
        "solved in a few samples, a maze's thousands go in large rounds)",
    )


class _Tree:
    def __init__(self, root: np.ndarray) -> None:
        self.nn = NearestNeighbors()
        self.nn.add(root)
        self.parents = [-1]

    @property
    def root(self) -> np.ndarray:
        return self.nn.points[0]

    def add_one(self, point: np.ndarray, parent: int) -> int:
        self.parents.append(parent)
        return self.nn.add(point)

    def add_many(self, points: np.ndarray, parents: np.ndarray) -> np.ndarray:
        self.parents.extend(parents.tolist())
        return self.nn.add_many(points)

    def path_to(self, node: int) -> np.ndarray:
        return trace(np.array(self.parents), self.nn.points, node)


class RRTConnect:
    name = "rrt-connect"

    def __init__(self, params: RRTParams | None = None) -> None:
        if params is None or isinstance(params, RRTConnectParams):
            self.params = params or RRTConnectParams()
        else:  # the family's shared parameters, with the default batch
            self.params = RRTConnectParams(**params.model_dump())

    def _classic_sample(
        self, a: _Tree, b: _Tree, grid: InflatedGrid, rng: np.random.Generator, edges: list
    ) -> tuple[int, int] | None:
        """One sample the classic way: extend ``a`` toward it, then connect ``b`` toward the new node step
        by step; returns the joint (node of a, node of b) when b reaches it."""
        p = self.params
        target = b.root if rng.random() < p.goal_bias else sample_free(grid, rng)
        near = a.nn.nearest(target)
        origin = a.nn.points[near].copy()
        new = steer(origin, target, p.step_length)
        if not grid.segment_free(origin, new, p.check_step):
            return None
        joint_a = a.add_one(new, near)
        edges.append(np.array([[origin, new]]))
        while True:
            near = b.nn.nearest(new)
            origin = b.nn.points[near].copy()
            step = steer(origin, new, p.step_length)
            if not grid.segment_free(origin, step, p.check_step):
                return None
            edges.append(np.array([[origin, step]]))
            if step[0] == new[0] and step[1] == new[1]:
                return joint_a, near  # the segment origin -> new is free: the trees meet
            b.add_one(step, near)

    def _extend(
        self, tree: _Tree, targets: np.ndarray, grid: InflatedGrid, edges: list
    ) -> tuple[np.ndarray, np.ndarray]:
        """Extend ``tree`` toward each of targets (k, 2); returns the new nodes' points (m, 2) and indices (m,)."""
        p = self.params
        near = tree.nn.nearest_many(targets)
        origin = tree.nn.points[near]
        new = steer_many(origin, targets, p.step_length)
        ok = grid.segments_free(origin, new, p.check_step)
        if not ok.any():
            return new[:0], near[:0]
        edges.append(np.stack([origin[ok], new[ok]], axis=1))
        return new[ok], tree.add_many(new[ok], near[ok])

    def _connect(self, tree: _Tree, targets: np.ndarray, grid: InflatedGrid, edges: list) -> tuple[int, int]:
        """Connect ``tree`` toward each of targets (m, 2) along the ray from its nearest node; returns
        (target's position in targets, the tree node it joins) for the first ray that reaches its target,
        else (-1, -1) after adding the rays' free steps."""
        p = self.params
        near = tree.nn.nearest_many(targets)
        origin = tree.nn.points[near]
        length = segment_lengths(origin, targets)
        free = grid.free_length(origin, targets, p.check_step)
        reached = free >= length
        if reached.any():
            i = int(np.argmax(reached))
            edges.append(np.stack([origin[i : i + 1], targets[i : i + 1]], axis=1))
            return i, int(near[i])
        steps = np.floor(free / p.step_length).astype(np.intp)  # whole steps that run free, per ray
        if steps.sum() == 0:
            return -1, -1
        ray = np.repeat(np.arange(len(targets)), steps)
        j = np.arange(len(ray)) - np.repeat(np.cumsum(steps) - steps, steps) + 1  # 1, 2, ... along each ray
        points = origin[ray] + (j * p.step_length / length[ray])[:, None] * (targets[ray] - origin[ray])
        previous = np.where((j == 1)[:, None], origin[ray], np.roll(points, 1, axis=0))
        # each new edge checked at its own samples too (the ray's fall elsewhere along it), the nodes
        # of a ray kept up to its first blocked edge
        blocked = ~grid.segments_free(previous, points, p.check_step)
        upto = np.cumsum(blocked)  # blocked edges up to each node, all rays together
        starts = np.minimum(np.cumsum(steps) - steps, len(ray) - 1)  # each ray's first node
        keep = upto == np.repeat(upto[starts] - blocked[starts], steps)  # none blocked yet on its ray
        ray, j, points, previous = ray[keep], j[keep], points[keep], previous[keep]
        if len(ray) == 0:
            return -1, -1
        parents = tree.nn.n + np.arange(len(ray)) - 1  # a chain along each ray ...
        parents[j == 1] = near[ray[j == 1]]  # ... that starts at the ray's tree node
        edges.append(np.stack([previous, points], axis=1))
        tree.add_many(points, parents)
        return -1, -1

    def plan(self, grid: InflatedGrid, start: np.ndarray, goal: np.ndarray, rng: np.random.Generator) -> PlanResult:
        p = self.params
        start, goal = np.asarray(start, float), np.asarray(goal, float)
        check_query(grid, start, goal)
        t0 = time.perf_counter()
        a, b = _Tree(start), _Tree(goal)
        edges: list[np.ndarray] = []
        iterations = 0
        budget = p.samples_per_loop * p.max_loops
        joint = None
        if grid.segment_free(start, goal, p.check_step):
            joint = (0, 0)
        batch = min(p.first_batch, p.batch_size)
        while joint is None and iterations < budget:
            if iterations < p.classic_samples:
                iterations += 1
                joint = self._classic_sample(a, b, grid, rng, edges)
                if joint is None:
                    a, b = b, a
                continue
            k = min(batch, budget - iterations)
            batch = min(2 * batch, p.batch_size)
            iterations += k
            targets = sample_free_many(grid, rng, k)
            targets[rng.random(k) < p.goal_bias] = b.root
            new, index = self._extend(a, targets, grid, edges)
            if len(new):
                i, joined = self._connect(b, new, grid, edges)
                if i >= 0:
                    joint = (int(index[i]), joined)
                    break
            a, b = b, a
        if joint is None:
            raise no_path(self.name, p, f", batch_size {p.batch_size}")
        first = time.perf_counter() - t0
        if iterations == 0:  # start sees the goal directly
            raw = np.array([start, goal])
        else:
            raw = np.vstack([a.path_to(joint[0]), b.path_to(joint[1])[::-1]])
            if not np.allclose(raw[0], start):  # tree a is the goal tree
                raw = raw[::-1]
        path = smooth_path(raw, grid, p.check_step, rng, p.smoothing_iterations) if p.smooth else raw
        return PlanResult(
            path,
            raw,
            np.concatenate(edges) if edges else np.zeros((0, 2, 2)),
            self.name,
            a.nn.n + b.nn.n,
            first,
            time.perf_counter() - t0,
            iterations,
        )
