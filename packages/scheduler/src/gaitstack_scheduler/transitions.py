"""Transitions between gaits: the states they pass through and joint-target trajectories.

States: walk and run change through the standing pose; slope, stairs and the crouching walk through
the crouching pose; so walk -> stairs is walk -> stand -> crouch -> stairs and back the same way
(``transition_path``). Between two end states the joint targets follow either

- ``linear`` (the method's): ``q(t) = q0 + (q1 - q0) t / T`` — its velocity jumps at both ends, which
  a switch mid-stride (targets moving) turns into a torque-rate spike; or
- ``quintic``: the fifth-order polynomial that starts at the current target's position, velocity and
  acceleration and ends at rest on the goal, so the commanded velocity and acceleration are
  continuous: with ``s = t / T``, ``q(s) = c0 + c1 s + ... + c5 s^5`` per joint, ``c0 = q0``,
  ``c1 = v0 T``, ``c2 = a0 T^2 / 2`` and c3..c5 from the end conditions.

Duration (``transition_duration``): long enough for the velocity and acceleration bounds and a share
of the gait cycle, ``T = clip(max(k_c T_cycle, 1.875 |dq| / qdot_max, sqrt(5.77 |dq| / qddot_max),
|v0| / a_max), T_min, T_max)`` (1.875 and 5.77 are the quintic's peak velocity and acceleration per
unit move).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
from gaitstack import GaitstackError

POSE_OF_GAIT = {"walk": "stand", "run": "stand", "slope": "crouch", "stairs": "crouch", "crouch": "crouch"}
"""The transition pose each gait starts from and ends in."""


def transition_path(from_gait: str, to_gait: str) -> list[str]:
    """The states from one gait to another, both included: ``walk -> stand -> crouch -> stairs``."""
    for gait in (from_gait, to_gait):
        if gait not in POSE_OF_GAIT:
            raise GaitstackError(f"unknown gait '{gait}'", where="transition", choices=POSE_OF_GAIT, got=gait)
    if from_gait == to_gait:
        return [from_gait]
    a, b = POSE_OF_GAIT[from_gait], POSE_OF_GAIT[to_gait]
    poses = [a] if a == b else [a, b]
    return [from_gait, *poses, to_gait]


@dataclass(frozen=True)
class JointTrajectory:
    """Joint targets (n,) from q0 to q1 over ``duration`` [s]; ``sample(t)`` -> (q, qd, qdd)."""

    q0: np.ndarray
    q1: np.ndarray
    duration: float
    kind: Literal["linear", "quintic"] = "quintic"
    v0: np.ndarray | None = None
    a0: np.ndarray | None = None

    @cached_property
    def coefficients(self) -> np.ndarray:
        """(6, n) quintic coefficients in s = t / T (row k multiplies s^k)."""
        T = self.duration
        q0, q1 = np.asarray(self.q0, float), np.asarray(self.q1, float)
        v0 = np.zeros_like(q0) if self.v0 is None else np.asarray(self.v0, float) * T
        a0 = np.zeros_like(q0) if self.a0 is None else np.asarray(self.a0, float) * T * T
        c0, c1, c2 = q0, v0, a0 / 2
        d = q1 - c0 - c1 - c2  # remaining displacement at s = 1
        # end at rest: q(1) = q1, q'(1) = 0, q''(1) = 0
        m = np.array([[1, 1, 1], [3, 4, 5], [6, 12, 20]], dtype=float)
        rhs = np.stack([d, -(c1 + 2 * c2), -2 * c2])
        c3, c4, c5 = np.linalg.solve(m, rhs)
        return np.stack([c0, c1, c2, c3, c4, c5])

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        T = self.duration
        s = min(max(t / T, 0.0), 1.0)
        if self.kind == "linear":
            q = self.q0 + (self.q1 - self.q0) * s
            v = (self.q1 - self.q0) / T if 0.0 <= t < T else np.zeros_like(self.q0)
            return q, v, np.zeros_like(self.q0)
        c = self.coefficients  # solved once per trajectory, not per sample
        powers = np.array([s**k for k in range(6)])
        dpowers = np.array([k * s ** max(k - 1, 0) for k in range(6)])
        ddpowers = np.array([k * (k - 1) * s ** max(k - 2, 0) for k in range(6)])
        return powers @ c, dpowers @ c / T, ddpowers @ c / (T * T)


def transition_duration(
    dq: np.ndarray,
    v0: np.ndarray | None = None,
    *,
    qdot_max: float = 4.0,
    qddot_max: float = 40.0,
    cycle: float = 0.8,
    k_cycle: float = 0.5,
    t_min: float = 0.2,
    t_max: float = 1.5,
) -> float:
    """The transition time [s] for a joint move ``dq`` (n,) [rad] starting at velocity ``v0`` (n,)."""
    move = float(np.max(np.abs(dq))) if len(dq) else 0.0
    speed = float(np.max(np.abs(v0))) if v0 is not None and len(v0) else 0.0
    t = max(k_cycle * cycle, 1.875 * move / qdot_max, math.sqrt(5.77 * move / qddot_max), speed / qddot_max)
    return float(min(max(t, t_min), t_max))


def smoothness(
    trajectory: JointTrajectory, kp: np.ndarray, dt: float = 0.001, before: np.ndarray | None = None
) -> dict:
    """Peak commanded jerk [rad/s^3] and peak torque-rate proxy of a transition sampled at ``dt``.

    ``before``: the target velocity (n,) [rad/s] of the motion it interrupts (held for 5 samples
    before t = 0), so that a velocity jump at the switch counts. Torque rate: a PD joint that was
    following its target sees ``d tau / dt ~ kp |dv_target|`` for a jump ``dv_target`` of the target
    velocity within one sample; reported as ``kp x`` the largest such jump per second [N m/s].
    """
    ts = np.arange(0.0, trajectory.duration + 5 * dt, dt)
    q = np.stack([trajectory.sample(t)[0] for t in ts])
    lead_velocity = np.zeros_like(trajectory.q0) if before is None else np.asarray(before, float)
    lead = np.stack([trajectory.q0 - lead_velocity * dt * k for k in range(5, 0, -1)])
    q = np.concatenate([lead, q])
    v = np.diff(q, axis=0) / dt
    a = np.diff(v, axis=0) / dt
    j = np.diff(a, axis=0) / dt
    return {
        "peak_jerk": float(np.abs(j).max()),
        "peak_torque_rate": float((np.abs(np.diff(v, axis=0)) / dt * np.asarray(kp)).max()),
    }
