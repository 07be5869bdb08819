"""Registers the ``gait-scheduler``, the ``scheduled`` controller and the ``fire-scene`` course."""

from __future__ import annotations

import gaitstack

from gaitstack_scheduler.fire_scene import FireScene, FireSceneParams
from gaitstack_scheduler.scheduled_controller import Scheduled, ScheduledParams
from gaitstack_scheduler.switching_rule import GaitScheduler, GaitSchedulerParams


@gaitstack.hookimpl
def gaitstack_schedulers():
    yield gaitstack.SchedulerSpec(
        "gait-scheduler",
        "The method's switching rule (confidence, consecutive frames, boundary distance) with optional hysteresis and dwell",
        lambda params: GaitScheduler(params),
        GaitSchedulerParams,
    )


@gaitstack.hookimpl
def gaitstack_controllers():
    yield gaitstack.ControllerSpec(
        "scheduled",
        "Run the gait a scheduler picks from camera perception (a gait set of controllers)",
        Scheduled,
        ScheduledParams,
    )


@gaitstack.hookimpl
def gaitstack_terrains():
    yield gaitstack.TerrainSpec(
        "fire-scene",
        "The method's warehouse course: a 15 deg ramp, 9 steps of 0.15 m up and down, a 0.8 m x 1.6 m passage",
        FireScene,
        FireSceneParams,
    )
