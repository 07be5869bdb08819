"""The batched building blocks of RRT-Connect agree with the one-at-a-time ones: segment checks and free
lengths with ``segment_free``, batched nearest neighbours with brute force; and the planner's paths and
budget with batches only, classic samples only, and both."""

from __future__ import annotations

import numpy as np
import pytest
from gaitstack_planner_rrt.generated_maps import random_rooms_map
from gaitstack_planner_rrt.nearest_neighbors import NearestNeighbors
from gaitstack_planner_rrt.planning_result import PlanningError
from gaitstack_planner_rrt.rrt_connect import RRTConnect, RRTConnectParams

STEP = 0.5


@pytest.fixture(scope="module")
def rooms():
    return random_rooms_map(np.random.default_rng(5), rows=80, cols=120, n_boxes=30).inflate(0.1)


def _segments(grid, rng, k):
    free = grid.free_cells
    a = free[rng.integers(len(free), size=k)] + rng.random((k, 2))
    b = free[rng.integers(len(free), size=k)] + rng.random((k, 2))
    return a, b


def test_segments_free_agrees_with_segment_free(rooms):
    rng = np.random.default_rng(0)
    a, b = _segments(rooms, rng, 400)
    a[:5] = [-1.0, 3.0]  # outside the map: blocked
    want = np.array([rooms.segment_free(p, q, STEP) for p, q in zip(a, b)])
    assert np.array_equal(rooms.segments_free(a, b, STEP), want)
    assert 0.1 < want.mean() < 0.9  # both outcomes are exercised


def test_free_length_is_the_last_free_sample_before_the_first_blocked_one(rooms):
    rng = np.random.default_rng(2)
    a, b = _segments(rooms, rng, 300)
    free = rooms.free_length(a, b, STEP, chunk=8)  # small chunks: several rounds of the early exit
    assert np.array_equal(free, rooms.free_length(a, b, STEP, chunk=10_000))
    length = np.linalg.norm(b - a, axis=1)
    for p, q, f, n in zip(a, b, free, length):
        intervals = max(int(np.ceil(n / STEP)), 1)
        samples = p + np.linspace(0.0, 1.0, intervals + 1)[:, None] * (q - p)
        blocked = ~rooms.is_free_uv(samples)
        if not blocked.any():
            assert f == n
        else:
            first = int(np.argmax(blocked))
            assert f == pytest.approx(max(first - 1, 0) * n / intervals)
    assert (free < length - 1e-9).any() and (free == length).any()


def test_nearest_many_is_the_brute_force_nearest_through_rebuilds():
    rng = np.random.default_rng(3)
    nn = NearestNeighbors(capacity=8, rebuild_every=16)
    for _ in range(40):  # growth past the capacity and through several KD-tree rebuilds
        nn.add_many(rng.random((int(rng.integers(1, 30)), 2)) * 100)
        q = rng.random((25, 2)) * 100
        d2 = ((q[:, None, :] - nn.points[None, : nn.n]) ** 2).sum(axis=2)
        got = nn.nearest_many(q)
        assert np.allclose(d2[np.arange(25), got], d2.min(axis=1))
        assert nn.nearest(q[0]) == got[0] or np.isclose(d2[0, nn.nearest(q[0])], d2[0].min())
    assert nn._tree is not None and nn._in_tree > 0


@pytest.mark.parametrize(("classic", "batch"), [(0, 1), (0, 7), (0, 64), (32, 128), (10**9, 1)])
def test_batched_rrt_connect_finds_valid_paths_within_its_sample_budget(rooms, classic, batch):
    from .test_planners import assert_valid, free_queries

    planner = RRTConnect(RRTConnectParams(classic_samples=classic, batch_size=batch, first_batch=4))
    for q, (start, goal) in enumerate(free_queries(rooms, np.random.default_rng(4), 6)):
        result = planner.plan(rooms, start, goal, np.random.default_rng(q))
        assert_valid(result, rooms, start, goal, STEP)
        assert result.iterations <= planner.params.samples_per_loop * planner.params.max_loops
        segments = result.edges
        assert rooms.segments_free(segments[:, 0], segments[:, 1], STEP).all()  # every tree edge is free


def test_batched_rrt_connect_stops_at_the_budget_with_the_error():
    tight = RRTConnect(RRTConnectParams(samples_per_loop=10, max_loops=3, classic_samples=4, batch_size=8))
    walled = random_rooms_map(np.random.default_rng(0), rows=40, cols=60, n_boxes=0)
    walled.data[:, 30] = 100  # a wall splits the map
    inflated = walled.inflate(0.0)
    with pytest.raises(PlanningError, match="3 loops of 10 samples.*batch_size 8"):
        tight.plan(inflated, np.array([5.5, 20.5]), np.array([50.5, 20.5]), np.random.default_rng(0))
