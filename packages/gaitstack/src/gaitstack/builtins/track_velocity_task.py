"""``track-velocity``: stand, then follow a schedule of velocity commands."""

from __future__ import annotations

from typing import Any

import numpy as np
from pydantic import Field, model_validator

from gaitstack.sim.recorder import Recording
from gaitstack.specs import Params
from gaitstack.task import Task
from gaitstack.types import RobotState, VelocityCommand, wrap_angle


class CommandSegment(Params):
    duration: float = Field(..., gt=0, description="how long this command is held [s]")
    vx: float = Field(0.0, description="[m/s]")
    vy: float = Field(0.0, description="[m/s]")
    yaw_rate: float = Field(0.0, description="[rad/s]")


class Push(Params):
    time: float = Field(..., ge=0, description="start of the push after the run starts [s]")
    impulse: tuple[float, float, float] = Field(..., description="world-frame impulse on the base [N s]")
    duration: float = Field(0.1, gt=0, description="the impulse is spread over this time [s]")


class TrackVelocityParams(Params):
    duration: float = Field(10.0, gt=0, description="run length [s]; the last command holds to the end")
    stand_time: float = Field(1.0, ge=0, description="zero command at the start [s]")
    command: tuple[float, float, float] = Field(
        (0.3, 0.0, 0.0), description="(vx [m/s], vy [m/s], yaw_rate [rad/s]) after stand_time, unless schedule"
    )
    schedule: list[CommandSegment] = Field(default_factory=list, description="segments after stand_time")
    pushes: list[Push] = Field(default_factory=list, description="pushes on the base during the run")
    settle_time: float = Field(1.0, ge=0, description="ticks this soon after a command change are not scored [s]")
    tolerance: tuple[float, float, float] = Field(
        (0.1, 0.1, 0.2), description="success: mean abs error per component below these [m/s, m/s, rad/s]"
    )

    @model_validator(mode="after")
    def _fits(self) -> TrackVelocityParams:
        if self.stand_time >= self.duration:
            raise ValueError(f"stand_time ({self.stand_time}) must be shorter than duration ({self.duration})")
        return self


class TrackVelocity(Task):
    """The command is piecewise constant: zero for ``stand_time``, then ``command`` (or the
    ``schedule`` segments in order, the last one held). Success: no fall and mean absolute tracking
    error of each component within ``tolerance`` over the scored ticks."""

    def __init__(self, params: TrackVelocityParams) -> None:
        self.params = params
        self.duration = params.duration
        segments = params.schedule or [
            CommandSegment(
                duration=params.duration, vx=params.command[0], vy=params.command[1], yaw_rate=params.command[2]
            )
        ]
        self._starts = np.cumsum([params.stand_time] + [s.duration for s in segments[:-1]])  # (k,) [s]
        self._commands = [VelocityCommand(s.vx, s.vy, s.yaw_rate) for s in segments]
        self._t0 = 0.0

    def reset(self, context: Any, state: RobotState) -> None:
        self._t0 = state.t

    def command_at(self, t: float) -> VelocityCommand:
        """The command at time ``t`` after the start [s]."""
        if t < self.params.stand_time:
            return VelocityCommand()
        k = int(np.searchsorted(self._starts, t, side="right")) - 1
        return self._commands[min(k, len(self._commands) - 1)]

    def command(self, state: RobotState) -> VelocityCommand:
        return self.command_at(state.t - self._t0)

    def disturbance(self, state: RobotState) -> np.ndarray | None:
        t = state.t - self._t0
        for push in self.params.pushes:
            if push.time <= t < push.time + push.duration:
                return np.concatenate([np.asarray(push.impulse) / push.duration, np.zeros(3)])
        return None

    def error_mask(self, recording: Recording) -> np.ndarray:
        t = recording.t - self._t0
        changes = np.concatenate([[0.0], self._starts])
        since = t[:, None] - changes[None, :]  # (T, k+1)
        recent = ((since >= 0) & (since < self.params.settle_time)).any(axis=1)
        mask = ~recent & (t >= self.params.stand_time)
        return mask if mask.any() else np.ones_like(mask)

    def evaluate(self, recording: Recording, fell: bool, metrics: dict[str, Any]) -> dict[str, Any]:
        errors = metrics["mean_abs_error"]
        within = {c: errors[c] <= tol for c, tol in zip(VelocityCommand.COMPONENTS, self.params.tolerance, strict=True)}
        # lateral drift: largest sideways excursion from the start, in the start heading frame [m]
        yaw0 = recording.rpy[0, 2]
        offset = recording.base_pos[:, :2] - recording.base_pos[0, :2]
        lateral = -np.sin(yaw0) * offset[:, 0] + np.cos(yaw0) * offset[:, 1]
        return {
            "success": bool(all(within.values()) and not fell),
            "within_tolerance": within,
            "lateral_drift_m": float(np.abs(lateral).max()),
            # heading at the end minus at the start [rad], wrapped: how far the robot turned away
            "heading_change_rad": float(wrap_angle(recording.rpy[-1, 2] - yaw0)),
            # the heading unwrapped over the run [rad], signed: how far it turned in all (a 1 rad/s turn for 9 s: 9)
            "heading_turned_rad": float(np.unwrap(recording.rpy[:, 2])[-1] - yaw0),
        }
