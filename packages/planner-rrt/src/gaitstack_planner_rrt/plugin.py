"""Registers planners rrt, rrt-connect, rrt-star (and OMPL's: ompl-rrt-connect, ompl-rrt, ompl-rrt-star,
ompl-prm, with the ompl extra), follower dwa, terrain occupancy-map, task navigate
and the ``gaitstack plan`` command."""

from __future__ import annotations

import gaitstack

from gaitstack_planner_rrt.dwa import DWA, DWAParams
from gaitstack_planner_rrt.navigate_task import Navigate, NavigateParams
from gaitstack_planner_rrt.occupancy_map_terrain import MapParams, OccupancyMapTerrain
from gaitstack_planner_rrt.ompl_planners import OMPLParams, ompl_factory
from gaitstack_planner_rrt.rrt import RRT
from gaitstack_planner_rrt.rrt_connect import RRTConnect, RRTConnectParams
from gaitstack_planner_rrt.rrt_params import RRTParams
from gaitstack_planner_rrt.rrt_star import RRTStar, RRTStarParams

OMPL_PLANNERS = (
    ("ompl-rrt-connect", "RRTConnect", "OMPL's RRT-Connect on the same grid (extra: ompl)"),
    ("ompl-rrt", "RRT", "OMPL's RRT on the same grid (extra: ompl)"),
    ("ompl-rrt-star", "RRTstar", "OMPL's RRT* within a time budget on the same grid (extra: ompl)"),
    ("ompl-prm", "PRM", "OMPL's PRM within a time budget on the same grid (extra: ompl)"),
)


@gaitstack.hookimpl
def gaitstack_planners():
    yield gaitstack.PlannerSpec("rrt", "RRT with goal bias and shortcut smoothing", RRT, RRTParams)
    yield gaitstack.PlannerSpec(
        "rrt-connect",
        "Bidirectional RRT-Connect in batched rounds, with shortcut smoothing",
        RRTConnect,
        RRTConnectParams,
    )
    yield gaitstack.PlannerSpec("rrt-star", "Anytime RRT* within a time budget", RRTStar, RRTStarParams)
    for name, kind, text in OMPL_PLANNERS:
        yield gaitstack.PlannerSpec(name, text, ompl_factory(kind, name), OMPLParams)


@gaitstack.hookimpl
def gaitstack_followers():
    yield gaitstack.FollowerSpec("dwa", "Dynamic Window Approach on the inflated grid", DWA, DWAParams)


@gaitstack.hookimpl
def gaitstack_terrains():
    yield gaitstack.TerrainSpec(
        "occupancy-map", "Walls from a ROS map_server map's occupied cells", OccupancyMapTerrain, MapParams
    )


@gaitstack.hookimpl
def gaitstack_tasks():
    yield gaitstack.TaskSpec(
        "navigate", "Plan on a map, follow with a local planner, reach the goal", Navigate, NavigateParams
    )


@gaitstack.hookimpl
def gaitstack_cli(app):
    from gaitstack_planner_rrt.plan_cli import add_plan_command

    add_plan_command(app)
