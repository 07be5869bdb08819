"""Imitation terms for reference motions, composed as R = sum_i m_i r_i by the reward table.

Joint-error potential over joint groups (columns given in ``batch.groups``)::

    Phi(s) = l_legs |e_legs|^2 + l_arms |e_arms|^2 + l_waist |e_waist|^2,   e = q - q_ref

* ``imitation_tracking``: exp(-Phi(s))
* ``imitation_shaping``: potential-based shaping with psi = -Phi (progress toward the reference is
  rewarded): F = gamma psi(s') - psi(s) = Phi(s) - gamma Phi(s'), s the state one control step
  earlier (``q_prev`` against ``q_ref_prev``), s' the current one (``q`` against ``q_ref``). Being potential based (Ng, Harada
  and Russell 1999), it leaves the optimal policy unchanged.
* ``leg_distance``: -(max(0, d_min - |y_left - y_right|))^2, feet kept at least d_min apart sideways [m]
* ``gait_phase``: share of feet whose contact matches the reference's
* ``imitation_velocity``: exp(-|v - v_ref|^2 / sigma^2)
* ``base_stability``: exp(-(roll^2 + pitch^2) / sigma^2)
"""

from __future__ import annotations

import numpy as np
from gaitstack import Params
from pydantic import Field

from gaitstack_rewards.reward_batch import RewardBatch


class PotentialParams(Params):
    l_legs: float = Field(1.0, ge=0, description="weight of the leg-joint error")
    l_arms: float = Field(0.3, ge=0, description="weight of the arm-joint error")
    l_waist: float = Field(0.5, ge=0, description="weight of the waist-joint error")
    legs: str = Field("legs", description="batch.groups key of the leg columns")
    arms: str = Field("arms", description="batch.groups key of the arm columns")
    waist: str = Field("waist", description="batch.groups key of the waist columns")


class ShapingParams(PotentialParams):
    gamma: float = Field(0.99, gt=0, le=1, description="discount of the learner")


class LegDistanceParams(Params):
    d_min: float = Field(0.15, ge=0, description="minimum lateral foot distance [m]")
    left: int = Field(0, ge=0, description="foot index of the left foot")
    right: int = Field(1, ge=0, description="foot index of the right foot")


class SigmaParams(Params):
    sigma: float = Field(0.5, gt=0, description="width of the exponential kernel (units of the quantity)")


def joint_error_potential(
    q: np.ndarray, q_ref: np.ndarray, groups: dict[str, np.ndarray], p: PotentialParams
) -> np.ndarray:
    e = q - q_ref
    total = np.zeros(len(q))
    for key, weight in ((p.legs, p.l_legs), (p.arms, p.l_arms), (p.waist, p.l_waist)):
        cols = groups.get(key)
        if cols is not None and len(cols):
            total += weight * np.sum(e[:, cols] ** 2, axis=-1)
    return total


def make_tracking(p: PotentialParams):
    def imitation_tracking(b: RewardBatch) -> np.ndarray:
        phi = joint_error_potential(
            b.need("q", "imitation_tracking"),
            b.need("q_ref", "imitation_tracking"),
            b.need("groups", "imitation_tracking"),
            p,
        )
        return np.exp(-phi)

    return imitation_tracking


def make_shaping(p: ShapingParams):
    def imitation_shaping(b: RewardBatch) -> np.ndarray:
        groups = b.need("groups", "imitation_shaping")
        phi_prev = joint_error_potential(
            b.need("q_prev", "imitation_shaping"), b.need("q_ref_prev", "imitation_shaping"), groups, p
        )
        phi_now = joint_error_potential(
            b.need("q", "imitation_shaping"), b.need("q_ref", "imitation_shaping"), groups, p
        )
        return phi_prev - p.gamma * phi_now

    return imitation_shaping


def make_leg_distance(p: LegDistanceParams):
    def leg_distance(b: RewardBatch) -> np.ndarray:
        pos = b.need("foot_pos", "leg_distance")
        gap = np.abs(pos[:, p.left, 1] - pos[:, p.right, 1])
        return -(np.maximum(0.0, p.d_min - gap) ** 2)

    return leg_distance


def gait_phase(b: RewardBatch) -> np.ndarray:
    return np.mean(b.need("foot_contact", "gait_phase") == b.need("contact_ref", "gait_phase"), axis=-1)


def make_velocity(p: SigmaParams):
    def imitation_velocity(b: RewardBatch) -> np.ndarray:
        err = b.need("base_lin_vel", "imitation_velocity") - b.need("base_lin_vel_ref", "imitation_velocity")
        return np.exp(-np.sum(err**2, axis=-1) / p.sigma**2)

    return imitation_velocity


def make_stability(p: SigmaParams):
    def base_stability(b: RewardBatch) -> np.ndarray:
        rpy = b.need("rpy", "base_stability")
        return np.exp(-(rpy[:, 0] ** 2 + rpy[:, 1] ** 2) / p.sigma**2)

    return base_stability
