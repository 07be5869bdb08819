"""Run-loop sensors ``depth-rays`` and ``terrain-lidar``: the student's onboard rays
(:mod:`gaitstack_tvae.onboard_rays`) as manifest ``[[sensors]]``, so that a student runs in the ordinary run
loop on what it was trained with. Readings: ``depth`` (rows * cols,) float32 (distance / far) and ``heights``
(bins,) float32 [m], each with ``t``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import numpy as np
from gaitstack import Sensor
from pydantic import Field

from gaitstack_tvae.onboard_rays import DepthRays, DepthRaysParams, TerrainLidar, TerrainLidarParams

if TYPE_CHECKING:
    from gaitstack import World


class DepthRaysSensorParams(DepthRaysParams):
    rate_hz: float = Field(10.0, gt=0, le=500, description="images per second [Hz] (the student's: 10)")
    record_hz: float = Field(0.0, ge=0, le=500, description="images per second kept in the run folder")


class TerrainLidarSensorParams(TerrainLidarParams):
    rate_hz: float = Field(50.0, gt=0, le=500, description="scans per second [Hz] (the student's: every control step)")
    record_hz: float = Field(0.0, ge=0, le=500, description="scans per second kept in the run folder")


class DepthRaysSensor(Sensor):
    def __init__(self, params: DepthRaysSensorParams) -> None:
        self.p = params
        self.rate_hz, self.record_hz = params.rate_hz, params.record_hz

    def reset(self, world: World) -> None:
        self.rays = DepthRays(self.p, world.indices.base_body)

    def read(self, world: World, data: mujoco.MjData) -> dict[str, np.ndarray]:
        return {"depth": self.rays.read(world.model, data), "t": np.array(data.time)}


class TerrainLidarSensor(Sensor):
    def __init__(self, params: TerrainLidarSensorParams) -> None:
        self.p = params
        self.rate_hz, self.record_hz = params.rate_hz, params.record_hz

    def reset(self, world: World) -> None:
        self.rays = TerrainLidar(self.p, world.indices.base_body)

    def read(self, world: World, data: mujoco.MjData) -> dict[str, np.ndarray]:
        return {"heights": self.rays.read(world.model, data), "t": np.array(data.time)}
