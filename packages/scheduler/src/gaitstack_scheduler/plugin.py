"""Registers the ``gait-scheduler``."""

from __future__ import annotations

import gaitstack

from gaitstack_scheduler.switching_rule import GaitScheduler, GaitSchedulerParams


@gaitstack.hookimpl
def gaitstack_schedulers():
    yield gaitstack.SchedulerSpec(
        "gait-scheduler",
        "The method's switching rule (confidence, consecutive frames, boundary distance) with optional hysteresis and dwell",
        lambda params: GaitScheduler(params),
        GaitSchedulerParams,
    )
