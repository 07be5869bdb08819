"""OMPL's planners behind the gaitstack interface: registered, on the same inflated grid, their paths
collision-free at the check step, and failures the same clear errors as the project's planners."""

from __future__ import annotations

import numpy as np
import pytest
from gaitstack.registry import get_registry
from gaitstack_planner_rrt.planning_result import PlanningError

from .conftest import random_map
from .test_planners import assert_valid, free_queries, grid_from_pixels

pytest.importorskip("ompl", reason="the ompl-* planners need the ompl extra (gaitstack-planner-rrt[ompl])")

NAMES = ["ompl-rrt-connect", "ompl-rrt", "ompl-rrt-star", "ompl-prm"]


def planner(name: str, **params):
    spec = get_registry().get("planners", name)
    return spec.factory(spec.params.model_validate(params))


@pytest.mark.parametrize("name", NAMES)
def test_registered_ompl_planners_plan_collision_free_on_the_grid(name):
    # by an iteration budget, the time budget out of reach: a loaded machine plans the same (PRM, which
    # takes no iteration budget, returns at its first path: 20-130 ms here, against 30 s)
    budget = {"ompl-rrt-star": {"max_iterations": 3000}, "ompl-prm": {"time_budget": 30.0}}
    made = planner(name, **({"time_budget": 1e6} | budget.get(name, {})))
    rng = np.random.default_rng(2)
    inflated = grid_from_pixels(random_map(np.random.default_rng(0))).inflate(0.1)
    for start, goal in free_queries(inflated, rng, 4):
        result = made.plan(inflated, start, goal, np.random.default_rng(0))
        assert_valid(result, inflated, start, goal, made.params.check_step)
        assert result.planner == name and result.stats["motions_checked"] > 0


def test_prm_refuses_an_iteration_budget():
    from gaitstack.errors import GaitstackError

    with pytest.raises(GaitstackError, match="ompl-prm runs on a time budget only"):
        planner("ompl-prm", max_iterations=100)


def test_ompl_no_path_and_bad_query_are_clear_errors():
    pixels = np.full((40, 60), 254, dtype=np.uint8)
    pixels[:, 30] = 0  # a wall splits the map
    inflated = grid_from_pixels(pixels).inflate(0.0)
    made = planner("ompl-rrt-connect", time_budget=1e6, max_iterations=500)
    with pytest.raises(PlanningError, match="OMPL RRTConnect found no path within .* or 500 iterations.*Raise time"):
        made.plan(inflated, np.array([5.5, 20.5]), np.array([50.5, 20.5]), np.random.default_rng(0))
    with pytest.raises(PlanningError, match="goal .* inside an obstacle"):
        made.plan(inflated, np.array([5.5, 20.5]), np.array([30.5, 20.5]), np.random.default_rng(0))
