"""OMPL's planners (the ``ompl`` package, an optional extra) as gaitstack planners on the same grid.

``ompl-rrt-connect``, ``ompl-rrt``, ``ompl-rrt-star`` and ``ompl-prm`` plan in OMPL's 2-D real
vector space over the map's grid coordinates [cells], on the very inflated grid the project's own
planners use. A motion is checked in bulk: a Python ``MotionValidator`` samples the whole segment every
``check_step`` cells in one numpy call (``InflatedGrid.segment_free``, the check of ``rrt`` and
``rrt-connect``), instead of OMPL calling back into Python for every state along it. The path is
OMPL's, simplified by OMPL's ``simplifySolution`` when ``simplify`` (the counterpart of the
project's shortcut smoothing), and checked once more on the grid.

The project's planners stay the readable reference (``rrt.py``, ``rrt_connect.py``): these are for
speed where OMPL's C++ is faster. OMPL draws from its own random generator, seeded from the first
plan's ``rng`` (``ompl.util.RNG.setSeed`` takes a seed once per process), so a process's sequence of
plans repeats, not each plan on its own.
"""

from __future__ import annotations

import time
from typing import Literal

import numpy as np
from gaitstack import GaitstackError, Params
from pydantic import Field

from gaitstack_planner_rrt.occupancy_grid import InflatedGrid
from gaitstack_planner_rrt.planning_result import PlanningError, PlanResult
from gaitstack_planner_rrt.rrt_params import check_query

OMPLPlannerName = Literal["RRTConnect", "RRT", "RRTstar", "PRM"]
_SEEDED = False


class OMPLParams(Params):
    range: float = Field(10.0, gt=0, description="OMPL's extension range [cells] (the project's step_length)")
    check_step: float = Field(0.5, gt=0, le=1.0, description="collision-check spacing along a motion [cells]")
    time_budget: float = Field(
        1.0,
        gt=0,
        description="OMPL's planning time [s]: RRT-Connect, RRT and PRM stop at the first path, "
        "RRT* and PRM refine until the budget ends",
    )
    max_iterations: int | None = Field(
        None,
        ge=1,
        description="also stop after this many of OMPL's termination checks (about one per iteration): a "
        "budget in work, not in wall-clock time, so that a loaded machine plans the same; unset: time only",
    )
    goal_bias: float = Field(0.05, ge=0, le=1, description="probability of sampling the goal (RRT, RRT*)")
    simplify: bool = Field(True, description="simplify the path with OMPL's simplifySolution")


def import_ompl():
    """(ompl.base, ompl.geometric, ompl.util), or a clear error naming the extra to install."""
    try:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou
    except ImportError:
        raise GaitstackError(
            "the ompl-* planners need OMPL's Python package, which is not installed",
            where="planner",
            fix="Install the extra: pip install 'gaitstack-planner-rrt[ompl]' (or uv sync, in the gaitstack "
            "workspace), or use the project's own planners rrt, rrt-connect, rrt-star",
        ) from None
    return ob, og, ou


class OMPLPlanner:
    """One of OMPL's geometric planners behind the gaitstack planner interface (``plan``)."""

    def __init__(self, kind: OMPLPlannerName, name: str, params: OMPLParams | None = None) -> None:
        self.kind, self.name, self.params = kind, name, params or OMPLParams()
        import_ompl()  # fail at build time, not at the first plan
        if kind == "PRM" and self.params.max_iterations is not None:
            # PRM grows its roadmap in a thread of its own, which evaluates the termination condition: a
            # Python one there waits for the interpreter the planning call holds (a deadlock)
            raise GaitstackError(
                "ompl-prm runs on a time budget only (max_iterations needs a Python termination check, "
                "which PRM's roadmap thread cannot call)",
                where="planner.params.max_iterations",
                fix="Leave max_iterations unset for ompl-prm (it returns at its first path within time_budget), or "
                "use ompl-rrt-star",
            )

    def plan(self, grid: InflatedGrid, start: np.ndarray, goal: np.ndarray, rng: np.random.Generator) -> PlanResult:
        ob, og, ou = import_ompl()
        p = self.params
        start, goal = np.asarray(start, float), np.asarray(goal, float)
        check_query(grid, start, goal)
        ou.setLogLevel(ou.LogLevel.LOG_ERROR)
        global _SEEDED
        if not _SEEDED:  # OMPL takes a seed once per process, before its first random number
            ou.RNG.setSeed(int(rng.integers(1, 2**31 - 1)))
            _SEEDED = True
        t0 = time.perf_counter()
        space, setup = grid_setup(grid, start, goal)
        info = setup.getSpaceInformation()
        checked = [0]

        class GridMotionValidator(ob.MotionValidator):
            """A whole motion in one numpy call on the inflated grid."""

            def checkMotion(self, s1, s2) -> bool:  # noqa: N802 (OMPL's name)
                checked[0] += 1
                return grid.segment_free(np.array([s1[0], s1[1]]), np.array([s2[0], s2[1]]), p.check_step)

        validator = GridMotionValidator(info)
        info.setMotionValidator(validator)
        planner = getattr(og, self.kind)(info)
        if hasattr(planner, "setRange"):
            planner.setRange(p.range)
        if hasattr(planner, "setGoalBias"):
            planner.setGoalBias(p.goal_bias)
        setup.setPlanner(planner)
        if p.max_iterations is None:
            condition = ob.timedPlannerTerminationCondition(p.time_budget)
        else:
            checks = [0]
            deadline = time.perf_counter() + p.time_budget

            def stop() -> bool:
                checks[0] += 1
                return checks[0] > p.max_iterations or time.perf_counter() > deadline

            condition = ob.PlannerTerminationCondition(stop)
        solved = setup.solve(condition)
        first = setup.getLastPlanComputationTime()
        if not solved or not setup.haveExactSolutionPath():
            within = f"{p.time_budget} s" + (f" or {p.max_iterations} iterations" if p.max_iterations else "")
            raise PlanningError(
                f"OMPL {self.kind} found no path within {within} (range {p.range} cells)",
                where="planner",
                fix="Raise time_budget (or max_iterations), shorten range for narrow passages, or check that the "
                "goal is reachable "
                "on the inflated map",
            )
        raw = _path_array(setup.getSolutionPath())
        if p.simplify:
            setup.simplifySolution()
        path = _path_array(setup.getSolutionPath())
        if not grid.path_free(path, p.check_step):  # never hand on a path the grid refuses
            path = raw
        data = ob.PlannerData(info)
        planner.getPlannerData(data)
        edges = []
        for i in range(data.numVertices()):
            s = data.getVertex(i).getState()
            for j in data.getEdges(i):
                e = data.getVertex(j).getState()
                edges.append(((s[0], s[1]), (e[0], e[1])))
        return PlanResult(
            path,
            raw,
            np.array(edges, dtype=float).reshape(-1, 2, 2),
            self.name,
            int(data.numVertices()),
            float(first),
            time.perf_counter() - t0,
            checked[0],
            stats={"ompl_planner": self.kind, "motions_checked": checked[0]},
        )


def grid_setup(grid: InflatedGrid, start: np.ndarray, goal: np.ndarray):
    """(space, SimpleSetup) of a plan on ``grid``: OMPL's 2-D real vector space over the grid's
    coordinates [cells], a state valid where its cell is free on the inflated grid, the query set."""
    ob, og, _ = import_ompl()
    rows, cols = grid.blocked.shape
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, 0.0)
    bounds.setHigh(0, float(cols))
    bounds.setLow(1, 0.0)
    bounds.setHigh(1, float(rows))
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)
    blocked = grid.blocked

    def state_valid(state) -> bool:  # single states (samples, the start and goal; OMPL's own motion checks)
        u, v = state[0], state[1]
        return 0 <= u < cols and 0 <= v < rows and not blocked[int(v), int(u)]

    setup.setStateValidityChecker(state_valid)
    a, b = space.allocState(), space.allocState()
    a[0], a[1], b[0], b[1] = float(start[0]), float(start[1]), float(goal[0]), float(goal[1])
    setup.setStartAndGoalStates(a, b)
    return space, setup


def _path_array(path) -> np.ndarray:
    return np.array([[path.getState(i)[0], path.getState(i)[1]] for i in range(path.getStateCount())])


def ompl_factory(kind: OMPLPlannerName, name: str):
    """A planner factory for the registry: params -> OMPLPlanner."""

    def make(params: OMPLParams) -> OMPLPlanner:
        return OMPLPlanner(kind, name, params)

    return make
