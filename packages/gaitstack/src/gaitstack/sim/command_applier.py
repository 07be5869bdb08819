"""Writes a :class:`JointCommand` into the PD servo actuators built by the world builder.

See :mod:`gaitstack.world.builder` for the actuator law: per actuator, ``gain = kp`` (1 where
kp = 0), ``bias = [0, -kp, -kd]`` and ``ctrl = (kp q + kd qd + tau_ff) / gain``, so that MuJoCo
evaluates ``tau = kp (q - q_meas) + kd (qd - qd_meas) + tau_ff`` at every physics step.
"""

from __future__ import annotations

import mujoco
import numpy as np

from gaitstack.errors import GaitstackError
from gaitstack.types import JointCommand
from gaitstack.world.builder import World


class CommandApplier:
    """``apply(data, command)``: the JointCommand into the world's PD servo actuators (gains
    rewritten only when they change). Public as ``gaitstack.PDServo``."""

    def __init__(self, world: World) -> None:
        self._model = world.model
        self._act = world.indices.actuators
        self._n = len(self._act)
        self._names = world.robot.joint_names

        # the model's gain/bias arrays are rewritten only when the commanded gains change, compared
        # by value (the bytes of kp and kd), so in-place edits by a controller are seen too
        self._gain_key = b""
        self._gain = np.ones(self._n)

    def _check(self, command: JointCommand) -> None:
        n = self._n
        for field in ("q", "qd", "kp", "kd", "tau_ff"):
            value = getattr(command, field)
            if np.shape(value) != (n,):
                raise GaitstackError(
                    f"controller returned JointCommand.{field} of shape {np.shape(value)}, expected ({n},)",
                    where="controller",
                    fix=f"Give one value per actuated joint: {', '.join(self._names)}",
                )

    def apply(self, data: mujoco.MjData, command: JointCommand) -> None:
        kp, kd = command.kp, command.kd
        key = np.asarray(kp, dtype=float).tobytes() + np.asarray(kd, dtype=float).tobytes()
        if key != self._gain_key:
            self._check(command)
            kp = np.asarray(kp, dtype=float)
            kd = np.asarray(kd, dtype=float)
            self._gain = np.where(kp > 0, kp, 1.0)
            model = self._model
            model.actuator_gainprm[self._act, 0] = self._gain
            model.actuator_biasprm[self._act, 1] = -kp
            model.actuator_biasprm[self._act, 2] = -kd
            self._gain_key = key
        if (
            np.shape(command.q) != self._gain.shape
            or np.shape(command.qd) != self._gain.shape
            or (np.shape(command.tau_ff) != self._gain.shape)
        ):
            self._check(command)
        data.ctrl[self._act] = (kp * command.q + kd * command.qd + command.tau_ff) / self._gain


PDServo = CommandApplier
