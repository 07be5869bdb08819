"""Registers the ``lidar-2d`` sensor and the ``amcl`` localiser."""

from __future__ import annotations

import gaitstack

from gaitstack_localization.amcl_localizer import AMCLLocalizer, AMCLLocalizerParams
from gaitstack_localization.lidar_2d import Lidar2D, Lidar2DParams


@gaitstack.hookimpl
def gaitstack_sensors():
    yield gaitstack.SensorSpec(
        "lidar-2d",
        "Planar laser scanner (mj_multiRay), Hokuyo-like defaults, noise and dropouts",
        Lidar2D,
        Lidar2DParams,
    )


@gaitstack.hookimpl
def gaitstack_localizers():
    yield gaitstack.LocalizerSpec(
        "amcl",
        "Monte Carlo localisation on the map (ROS AMCL's algorithms) from a lidar-2d scan and drifting odometry",
        AMCLLocalizer,
        AMCLLocalizerParams,
    )
