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
        act = np.asarray(world.indices.actuators, dtype=np.intp)
        self._act = act
        self._n = len(act)
        self._shape = (self._n,)
        self._names = world.robot.joint_names
        # the actuators in id order 0..n-1 (every robot gaitstack builds): ctrl[:n] is a plain slice
        self._ctrl_slice = slice(0, self._n) if np.array_equal(act, np.arange(self._n)) else None

        # the model's gain/bias arrays are rewritten only when the commanded gains change, compared
        # by value (the bytes of kp and kd), so in-place edits by a controller are seen too
        self._gain_key = b""
        self._gain = np.ones(self._n)
        self._ctrl = np.zeros(self._n)  # this tick's ctrl before it is written (n,)
        self._scratch = np.zeros(self._n)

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

    def _arrays(self, command: JointCommand) -> tuple[np.ndarray, ...]:
        """(q, qd, kp, kd, tau_ff) as (n,) arrays: as they are when the controller gave float arrays of
        the right shape (the fast path), else checked and converted."""
        q, qd, kp, kd, tau = command.q, command.qd, command.kp, command.kd, command.tau_ff
        shape = self._shape
        try:
            ok = q.shape == shape and qd.shape == shape and tau.shape == shape and kp.shape == shape
            ok = ok and kd.shape == shape
        except AttributeError:  # lists or scalars
            ok = False
        if not ok:
            self._check(command)
            q, qd, kp, kd, tau = (np.asarray(v, dtype=float) for v in (q, qd, kp, kd, tau))
        return q, qd, kp, kd, tau

    def apply(self, data: mujoco.MjData, command: JointCommand) -> None:
        """``ctrl = (kp q + kd qd + tau_ff) / gain`` into ``data``; the model's gains follow kp, kd."""
        q, qd, kp, kd, tau = self._arrays(command)
        key = kp.tobytes() + kd.tobytes()
        if key != self._gain_key:
            gain = np.where(kp > 0, kp, 1.0)
            model = self._model
            model.actuator_gainprm[self._act, 0] = gain
            model.actuator_biasprm[self._act, 1] = -kp
            model.actuator_biasprm[self._act, 2] = -kd
            self._gain = gain
            self._gain_key = key
        ctrl, scratch = self._ctrl, self._scratch
        np.multiply(kp, q, out=ctrl)
        np.multiply(kd, qd, out=scratch)
        ctrl += scratch
        ctrl += tau
        ctrl /= self._gain
        if self._ctrl_slice is not None:
            data.ctrl[self._ctrl_slice] = ctrl
        else:
            data.ctrl[self._act] = ctrl


PDServo = CommandApplier
