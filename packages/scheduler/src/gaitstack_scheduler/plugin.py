"""Registers the ``gait-scheduler`` and the ``scheduled`` controller."""

from __future__ import annotations

import gaitstack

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
