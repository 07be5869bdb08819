"""``walk-forward``: zero velocity command (open-loop gaits ignore it); success if the robot stays
up and walks at least ``min_distance`` along +x. Replays evolved gaits (``best.toml``)."""

from __future__ import annotations

from typing import Any

import numpy as np
from gaitstack import Params, Recording, RobotState, Task, VelocityCommand
from pydantic import Field


class WalkForwardParams(Params):
    duration: float = Field(10.0, gt=0, description="run length [s]")
    min_distance: float = Field(0.1, description="distance along +x that counts as walking [m]")


class WalkForward(Task):
    def __init__(self, params: WalkForwardParams) -> None:
        self.params = params
        self.duration = params.duration

    def command(self, state: RobotState) -> VelocityCommand:
        return VelocityCommand()

    def evaluate(self, recording: Recording, fell: bool, metrics: dict[str, Any]) -> dict[str, Any]:
        pos = recording.base_pos
        d = pos[-1] - pos[0]
        path = float(np.linalg.norm(np.diff(pos[:, :2], axis=0), axis=1).sum())
        return {
            "success": bool(d[0] >= self.params.min_distance and not fell),
            "forward_m": float(d[0]),
            "lateral_m": float(abs(d[1])),
            "straightness": float(d[0] / path) if path > 1e-6 else 0.0,
        }
