"""``stand``: zero command; success if the robot stays up near its start and at height."""

from __future__ import annotations

from typing import Any

import numpy as np
from pydantic import Field

from gaitstack.controller import ControlContext
from gaitstack.sim.recorder import Recording
from gaitstack.specs import Params
from gaitstack.task import Task
from gaitstack.types import RobotState, VelocityCommand


class StandParams(Params):
    duration: float = Field(5.0, gt=0, description="run length [s]")
    max_drift: float = Field(0.10, gt=0, description="allowed horizontal drift of the base [m]")
    height_tolerance: float = Field(
        0.05, gt=0, description="allowed |final base height - nominal| over the terrain [m]"
    )


class Stand(Task):
    def __init__(self, params: StandParams) -> None:
        self.params = params
        self.duration = params.duration

    def reset(self, context: ControlContext, state: RobotState) -> None:
        self._world = context.world
        self._nominal = context.robot.nominal_base_height

    def command(self, state: RobotState) -> VelocityCommand:
        return VelocityCommand()

    def evaluate(self, recording: Recording, fell: bool, metrics: dict[str, Any]) -> dict[str, Any]:
        pos = recording.base_pos
        drift = float(np.linalg.norm(pos[:, :2] - pos[0, :2], axis=1).max())
        x, y, z = pos[-1]
        final_height = float(z - self._world.ground_height(x, y))
        ok = drift <= self.params.max_drift and abs(final_height - self._nominal) <= self.params.height_tolerance
        return {
            "success": bool(ok and not fell),
            "drift_m": drift,
            "final_base_height_m": final_height,
            "nominal_base_height_m": self._nominal,
        }
