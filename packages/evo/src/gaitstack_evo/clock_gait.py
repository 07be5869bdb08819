"""``rhex-clock``: RHex's alternating-tripod clock gait, an 8-parameter open-loop gait.

Leg angle reference (0 = leg straight down, increasing = foot moving backward, so the body moves
forward) over one period T, for a tripod at clock phase s = (t / T + shift) mod 1::

    stance     (s < d):  theta = phi_o - phi_s / 2 + phi_s * s / d                     slow sweep
    recirculation:       theta = phi_o + phi_s / 2 + (2 pi - phi_s) (s - d) / (1 - d)   fast return

a piecewise-linear reference with two knot points (the ends of the stance sweep), continuous over
full turns (each cycle adds 2 pi). Tripod A = L1, R2, L3 has shift 0, tripod B = R1, L2, R3 shift 1/2.
The reference is low-pass filtered, ``theta_f <- theta_f + alpha (theta - theta_f)`` each tick (alpha
the smoothing factor, 1 = none), and tracked by hip PD with gains kp, kd. Steering changes the stride
per side: the left legs sweep ``phi_s (1 - trim / 2 - k_turn * yaw_rate)``, the right legs
``phi_s (1 + trim / 2 + k_turn * yaw_rate)`` (a longer stride on the right turns left).

Parameters (the genotype, in this order): period [s], duty [-], sweep phi_s [rad], offset phi_o [rad],
kp [N m/rad], kd [N m s/rad], smoothing alpha [-], trim [rad].
"""

from __future__ import annotations

import math

import numpy as np
from gaitstack import ControlContext, Controller, GaitstackError, JointCommand, Params, RobotState, VelocityCommand
from pydantic import Field

GENES = ("period", "duty", "sweep", "offset", "kp", "kd", "smoothing", "trim")
TRIPOD_B = ("R1", "L2", "R3")


class ClockGaitParams(Params):
    period: float = Field(0.6, gt=0.05, description="gait period [s]")
    duty: float = Field(0.5, gt=0.05, lt=0.95, description="stance share of the period [-]")
    sweep: float = Field(0.8, gt=0.0, lt=2 * math.pi, description="stance sweep angle phi_s [rad]")
    offset: float = Field(0.0, description="centre of the stance sweep phi_o [rad]")
    kp: float = Field(20.0, gt=0, description="hip stiffness [N m/rad]")
    kd: float = Field(0.5, ge=0, description="hip damping [N m s/rad]")
    smoothing: float = Field(1.0, gt=0, le=1, description="low-pass factor of the reference per tick [-]")
    trim: float = Field(0.0, description="right-minus-left stride difference, fraction of the sweep [-] (trim)")
    k_turn: float = Field(0.3, description="stride difference per commanded yaw rate [1 per rad/s]")
    start_time: float = Field(0.0, ge=0, description="stand still this long first [s]")

    @classmethod
    def from_genotype(cls, genes: np.ndarray, **extra) -> ClockGaitParams:
        genes = np.asarray(genes, dtype=float)
        if genes.shape != (len(GENES),):
            raise GaitstackError(
                f"clock-gait genotype of length {genes.size}, expected {len(GENES)} ({', '.join(GENES)})",
                where="genotype",
            )
        return cls(**dict(zip(GENES, genes.tolist())), **extra)


def clock_angle(s: np.ndarray, duty: float, sweep: float | np.ndarray, offset: float) -> tuple[np.ndarray, np.ndarray]:
    """(theta [rad], dtheta/ds [rad per cycle]) at clock phases s in [0, 1) (no full turns added);
    ``sweep`` a number or one per leg, broadcast against ``s`` (..., legs)."""
    stance = s < duty
    theta = np.where(
        stance,
        offset - sweep / 2 + sweep * s / duty,
        offset + sweep / 2 + (2 * math.pi - sweep) * (s - duty) / (1 - duty),
    )
    rate = np.where(stance, sweep / duty, (2 * math.pi - sweep) / (1 - duty))
    return theta, rate


class ClockReference:
    """The clock reference over many times at once: ``at(t (T,), yaw_rate) -> (theta (T, 6),
    theta_dot (T, 6))`` [rad, rad/s], unfiltered, for hips named as rhex's (``L1_hip`` ...): the tripod
    shifts and the per-side stride of the module docstring. :class:`ClockGait` reads it one time at a
    time; the corridor trial's fast path (``steered_rollout.py``) tabulates a whole chunk."""

    def __init__(self, gait: ClockGaitParams, joint_names: tuple[str, ...] | list[str]) -> None:
        names = [n.split("_")[0] for n in joint_names]  # "L1_hip" -> "L1"
        self.p = gait
        self.shift = np.array([0.5 if n in TRIPOD_B else 0.0 for n in names])  # (6,)
        self.side = np.array([1.0 if n.startswith("L") else -1.0 for n in names])  # (6,)

    def at(self, t: np.ndarray, yaw_rate: float) -> tuple[np.ndarray, np.ndarray]:
        p = self.p
        t = np.asarray(t, dtype=float)
        cycles = np.maximum(t - p.start_time, 0.0)[:, None] / p.period + self.shift  # (T, 6)
        s, turns = np.mod(cycles, 1.0), np.floor(cycles)
        scale = np.clip(1.0 - self.side * (p.trim / 2 + p.k_turn * yaw_rate), 0.2, 1.8)
        sweep = np.minimum(p.sweep * scale, 2 * math.pi - 0.1)  # (6,)
        theta, rate = clock_angle(s, p.duty, sweep, p.offset)
        rate = np.where((t < p.start_time)[:, None], 0.0, rate / p.period)
        return theta + 2 * math.pi * turns, rate


class ClockGait(Controller):
    def __init__(self, params: ClockGaitParams) -> None:
        self.p = params

    def reset(self, context: ControlContext, state: RobotState) -> None:
        robot = context.robot
        names = [n.split("_")[0] for n in robot.joint_names]  # "L1_hip" -> "L1"
        if len(names) != 6:
            raise GaitstackError(
                f"rhex-clock drives 6 hips, robot '{robot.name}' has {len(names)} joints", where="controller"
            )
        self._reference = ClockReference(self.p, robot.joint_names)
        self._t0 = state.t
        self._filtered = state.q.copy()
        self._n = len(names)
        self._kp, self._kd = np.full(self._n, self.p.kp), np.full(self._n, self.p.kd)

    def reference(self, t: float, yaw_rate: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Unfiltered (theta (6,), theta_dot (6,)) at time t after the start [s]."""
        theta, rate = self._reference.at(np.array([t]), yaw_rate)
        return theta[0], rate[0]

    def compute(self, state: RobotState, command: VelocityCommand) -> JointCommand:
        theta, rate = self.reference(state.t - self._t0, command.yaw_rate)
        self._filtered += self.p.smoothing * (theta - self._filtered)
        return JointCommand(self._filtered.copy(), rate, self._kp, self._kd, np.zeros(self._n))
