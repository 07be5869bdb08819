"""Every returned path is collision-free at the check step on the inflated grid; failure is an error."""

from __future__ import annotations

import numpy as np
import pytest
from gaitstack_planner_rrt.grid_shortest_path import grid_graph, shortest_length_cells
from gaitstack_planner_rrt.occupancy_grid import OccupancyGrid
from gaitstack_planner_rrt.planning_result import PlanningError
from gaitstack_planner_rrt.ros_map import load_map
from gaitstack_planner_rrt.rrt import RRT
from gaitstack_planner_rrt.rrt_connect import RRTConnect
from gaitstack_planner_rrt.rrt_params import RRTParams
from gaitstack_planner_rrt.rrt_star import RRTStar, RRTStarParams
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from .conftest import random_map

# RRT* by a sample budget (its wall-clock budget set out of reach), so a loaded machine plans the same
PLANNERS = [RRT(), RRTConnect(), RRTStar(RRTStarParams(time_budget=1e6, max_loops=40))]


def grid_from_pixels(pixels: np.ndarray, resolution: float = 0.05) -> OccupancyGrid:
    data = np.where(pixels == 0, 100, 0).astype(np.int8)
    return OccupancyGrid(np.flipud(data), resolution, (0.0, 0.0, 0.0))


def free_queries(inflated, rng, n, graph=None):
    """n start/goal pairs in free space with a grid path between them."""
    graph = graph if graph is not None else grid_graph(inflated)
    free = np.argwhere(~inflated.blocked)
    out = []
    while len(out) < n:
        (r1, c1), (r2, c2) = free[rng.integers(len(free), size=2)]
        s, g = np.array([c1 + 0.5, r1 + 0.5]), np.array([c2 + 0.5, r2 + 0.5])
        if np.isfinite(shortest_length_cells(inflated, s, g, graph)):
            out.append((s, g))
    return out


def assert_valid(result, inflated, start, goal, step):
    assert np.allclose(result.path[0], start) and np.allclose(result.path[-1], goal)
    assert inflated.path_free(result.path, step)
    assert inflated.path_free(result.raw_path, step)


@pytest.mark.parametrize("planner", PLANNERS, ids=lambda p: p.name)
def test_generated_maps(planner):
    rng = np.random.default_rng(1)
    for k in range(3):
        inflated = grid_from_pixels(random_map(np.random.default_rng(k))).inflate(0.1)
        for start, goal in free_queries(inflated, rng, 5):
            result = planner.plan(inflated, start, goal, np.random.default_rng(k))
            assert_valid(result, inflated, start, goal, planner.params.check_step)


@pytest.mark.parametrize("name", ["turtlebot3_world", "nav2_depot", "lse_arena"])
@pytest.mark.parametrize("planner", PLANNERS[:2], ids=lambda p: p.name)
def test_real_maps(real_map, name, planner):
    inflated = load_map(real_map(name)).inflate(0.1)
    rng = np.random.default_rng(0)
    graph = grid_graph(inflated)
    for start, goal in free_queries(inflated, rng, 5, graph):
        result = planner.plan(inflated, start, goal, np.random.default_rng(0))
        assert_valid(result, inflated, start, goal, planner.params.check_step)
        reference = shortest_length_cells(inflated, start, goal, graph)
        # sanity bound only (a path may go round an obstacle the other way); lengths: tools/bench
        assert result.length_cells <= 2.5 * reference + 2.0


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    map_seed=st.integers(0, 10_000),
    query_seed=st.integers(0, 10_000),
    radius=st.floats(0.0, 0.15),
    which=st.sampled_from([0, 1]),
)
def test_property_no_collision_on_random_maps(map_seed, query_seed, radius, which):
    inflated = grid_from_pixels(random_map(np.random.default_rng(map_seed), rows=60, cols=80, n_boxes=8)).inflate(
        radius
    )
    if inflated.free_fraction < 0.05:
        return
    rng = np.random.default_rng(query_seed)
    start, goal = free_queries(inflated, rng, 1)[0]
    planner = PLANNERS[which]
    try:
        result = planner.plan(inflated, start, goal, np.random.default_rng(query_seed))
    except PlanningError:
        return  # a clear error is allowed; a bad path is not
    assert_valid(result, inflated, start, goal, planner.params.check_step)


def test_no_path_is_an_error_naming_the_parameters():
    pixels = np.full((40, 60), 254, dtype=np.uint8)
    pixels[:, 30] = 0  # a wall splits the map
    inflated = grid_from_pixels(pixels).inflate(0.0)
    for planner in (RRT(RRTParams(max_loops=5)), RRTConnect(RRTParams(max_loops=5))):
        with pytest.raises(
            PlanningError, match="max_loops|5 loops of 50 samples.*step_length 10.0 cells.*check_step 0.5"
        ):
            planner.plan(inflated, np.array([5.5, 20.5]), np.array([50.5, 20.5]), np.random.default_rng(0))


def test_start_or_goal_outside_or_in_obstacle():
    pixels = np.full((40, 60), 254, dtype=np.uint8)
    pixels[10:20, 10:20] = 0
    inflated = grid_from_pixels(pixels).inflate(0.05)
    rrt = RRT()
    with pytest.raises(PlanningError, match="start .* outside the map"):
        rrt.plan(inflated, np.array([-3.0, 5.0]), np.array([30.5, 30.5]), np.random.default_rng(0))
    with pytest.raises(PlanningError, match="goal .* inside an obstacle"):
        rrt.plan(inflated, np.array([30.5, 5.5]), np.array([15.5, 25.5]), np.random.default_rng(0))


def test_seeded_and_deterministic():
    inflated = grid_from_pixels(random_map(np.random.default_rng(3))).inflate(0.1)
    start, goal = free_queries(inflated, np.random.default_rng(2), 1)[0]
    for planner in (RRT(), RRTConnect()):
        a = planner.plan(inflated, start, goal, np.random.default_rng(11))
        b = planner.plan(inflated, start, goal, np.random.default_rng(11))
        assert np.array_equal(a.path, b.path) and a.nodes == b.nodes


def test_rrt_star_path_never_lengthens_with_more_samples():
    # sample budgets, not time, so the runs are deterministic: the same random stream, a longer prefix.
    # Every node's cost is its true path length (rewiring shifts the descendants' costs), so the goal
    # cost is the traced path's length and it never grows (a lazy RRT* with stale descendant costs
    # can accept a rewire that lengthens the true path)
    inflated = grid_from_pixels(random_map(np.random.default_rng(5), n_boxes=20)).inflate(0.05)
    start, goal = np.array([3.5, 3.5]), np.array([150.5, 110.5])
    if not (inflated.is_free_uv(start) and inflated.is_free_uv(goal)):
        pytest.skip("generated map blocks the fixed query")
    lengths = []
    for loops in (2000, 4000, 8000):
        res = RRTStar(RRTStarParams(time_budget=1e6, smooth=False, max_loops=loops, samples_per_loop=1)).plan(
            inflated, start, goal, np.random.default_rng(0)
        )
        assert res.iterations == loops
        assert res.stats["raw_cost_cells"] == pytest.approx(res.length_cells, rel=1e-9)
        lengths.append(res.length_cells)
    assert lengths[0] >= lengths[1] >= lengths[2]
    assert lengths[2] < lengths[0]


def test_free_cell_lookup_matches_the_free_cells_in_row_major_order():
    """Planners draw the k-th free cell from int32 flat indices (4 bytes per cell, for 8000 x 8000 maps):
    the same cell, in the same order, as the (col, row) table it replaced, so seeded plans are unchanged."""
    from gaitstack_planner_rrt.generated_maps import random_rooms_map

    inflated = random_rooms_map(np.random.default_rng(3), rows=60, cols=90).inflate(0.1)
    rows, cols = np.nonzero(~inflated.blocked)
    expected = np.column_stack([cols, rows]).astype(float)
    assert inflated.free_index.dtype == np.int32 and len(inflated.free_index) == len(expected)
    for k in (0, 1, len(expected) // 2, len(expected) - 1):
        assert np.array_equal(inflated.free_cell(k), expected[k])
    assert np.array_equal(inflated.free_cells, expected)
