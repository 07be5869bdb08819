"""``pd-hold``: hold a named robot.toml pose under joint PD."""

from __future__ import annotations

import numpy as np
from pydantic import Field

from gaitstack.controller import ControlContext, Controller
from gaitstack.specs import Params
from gaitstack.types import JointCommand, RobotState, VelocityCommand


class PDHoldParams(Params):
    pose: str = Field("stand", description="robot.toml pose to hold")
    ramp_time: float = Field(0.5, ge=0, description="blend from the initial joint positions to the pose [s]")
    kp_scale: float = Field(1.0, gt=0, description="multiplies robot.toml pd.kp [-]")
    kd_scale: float = Field(1.0, ge=0, description="multiplies robot.toml pd.kd [-]")


class PDHold(Controller):
    """``q_ref(t) = q0 + s(t) (q_pose - q0)`` with ``s`` a smoothstep over ``ramp_time``;
    gains from robot.toml; ignores the velocity command (it cannot walk)."""

    def __init__(self, params: PDHoldParams) -> None:
        self.params = params

    def reset(self, context: ControlContext, state: RobotState) -> None:
        robot = context.robot
        self._target = robot.pose(self.params.pose)  # (n,) [rad]
        self._start = state.q.copy()
        self._t0 = state.t
        self._kp = robot.kp * self.params.kp_scale
        self._kd = robot.kd * self.params.kd_scale
        self._zeros = np.zeros(robot.n_joints)
        self._held = JointCommand(self._target, self._zeros, self._kp, self._kd, self._zeros)  # after the ramp

    def compute(self, state: RobotState, command: VelocityCommand) -> JointCommand:
        ramp = self.params.ramp_time
        elapsed = state.t - self._t0
        if elapsed >= ramp:
            return self._held
        s = min(max(elapsed / ramp, 0.0), 1.0)
        s = s * s * (3 - 2 * s)
        q_ref = self._start + s * (self._target - self._start)
        return JointCommand(q_ref, self._zeros, self._kp, self._kd, self._zeros)
