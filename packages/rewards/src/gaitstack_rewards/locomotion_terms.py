"""The quadruped velocity-tracking reward set. Each term is unweighted; the table weighs it.

=========================  ================================================  ==============
term                       value (B,)                                        default weight
=========================  ================================================  ==============
``lin_vel_xy_tracking``    exp(-c |v_d,xy - v_xy|^2), c = 0.8 s^2/m^2         10
``ang_vel_z_tracking``     exp(-c (omega_d - omega_z)^2), c = 4 s^2/rad^2      0 (humanoid set)
``yaw``                    yaw_error^2                                       -10
``heading_tracking``       exp(-yaw_error^2 / sigma^2), sigma = 0.5 rad         0 (humanoid set)
``ang_vel_z``              omega_z^2                                         -0.1
``ang_vel_xy``             |omega_xy|^2                                      -0.001
``torques``                |tau|^2                                           -1e-4
``joint_pos_deviation``    |q - q_init|^2                                    -0.005
``joint_vel``              |qdot|^2                                          -5e-4
``hip_deviation``          sum over hips |q_hip - q_init,hip|^2              -1
``foot_slip``              sum_i P_i |pdot_xy,i|^2 (P_i: foot i in contact)  -0.1
``foot_height``            sum_i (p_z,i - 0.1)^2 |pdot_xy,i|^0.5             -1
``action_rate``            |a_t - a_t-1|^2                                   -0.5
``action_smoothness``      |a_t - 2 a_t-1 + a_t-2|^2                         -0.5
``terminal``               1 where a calf or the body touches anything        -200
=========================  ================================================  ==============

``lin_vel_xy_tracking`` takes one parameter, ``scale`` (c above, default 0.8 s^2/m^2, the issue's
kernel): a sharper kernel (legged_gym's sigma = 0.25 m/s is c = 4) pays more for the last 0.1-0.2
m/s of error, where exp(-0.8 e^2) is nearly flat (0.97 at e = 0.2 m/s).
"""

from __future__ import annotations

import numpy as np
from gaitstack import NoParams, Params
from pydantic import Field

from gaitstack_rewards.reward_batch import RewardBatch


class TrackingScaleParams(Params):
    scale: float = Field(0.8, gt=0, description="kernel sharpness c of exp(-c |v_d - v|^2) [s^2/m^2]")


def _sq(x: np.ndarray) -> np.ndarray:
    return np.sum(x * x, axis=-1)


def lin_vel_xy_tracking(b: RewardBatch, scale: float = 0.8) -> np.ndarray:
    """exp(-scale |v_d,xy - v_xy|^2) (B,), velocities in the body frame [m/s], scale [s^2/m^2]."""
    err = b.need("command", "lin_vel_xy_tracking")[:, :2] - b.need("base_lin_vel", "lin_vel_xy_tracking")[:, :2]
    return np.exp(-scale * _sq(err))


class YawTrackingScaleParams(Params):
    scale: float = Field(4.0, gt=0, description="kernel sharpness c of exp(-c (omega_d - omega_z)^2) [s^2/rad^2]")
    heading_held: bool = Field(
        False,
        description="track the yaw rate the policy was shown (heading hold: omega_d + clip(k e)), legged_gym's heading "
        "mode, instead of the raw command omega_d",
    )


def ang_vel_z_tracking(b: RewardBatch, scale: float = 4.0, heading_held: bool = False) -> np.ndarray:
    """exp(-scale (omega_d - omega_z)^2) (B,): yaw-rate command tracking [rad/s], scale [s^2/rad^2].

    ``heading_held``: omega_d is the yaw rate of the command the policy observed (``held_command``: with heading hold
    the commanded rate plus the heading correction), as legged_gym's heading mode rewards it. Against the raw rate,
    a policy shown a correction it is not paid to follow can learn to ignore the yaw input: aliengo's trot fine-tuned
    with heading hold turned at 0.2 rad/s whatever the yaw-rate command (-1, 0 or 1 rad/s) after 11 M samples."""
    command = b.need("held_command" if heading_held else "command", "ang_vel_z_tracking")
    err = command[:, 2] - b.need("base_ang_vel", "ang_vel_z_tracking")[:, 2]
    return np.exp(-scale * err * err)


def yaw(b: RewardBatch) -> np.ndarray:
    return b.need("yaw_error", "yaw") ** 2


class HeadingTrackingParams(Params):
    sigma: float = Field(0.5, gt=0, description="heading error at which the reward falls to 1/e [rad]")


def heading_tracking(b: RewardBatch, sigma: float = 0.5) -> np.ndarray:
    """exp(-e^2 / sigma^2) (B,) of the heading error e = psi_d - psi [rad] (psi_d integrates the yaw-rate
    command): bounded and positive, unlike ``yaw``'s e^2, whose penalty grows without bound while a policy has
    not learnt to turn and can make ending the episode early pay (humanoid22's walk: held-out falls 1 -> 3 of
    16 in its first million samples with ``yaw`` at -1). A walking humanoid's pelvis swings the heading by
    +-0.15 rad within each step: exp(-0.09) = 0.91 at sigma 0.5."""
    e = b.need("yaw_error", "heading_tracking")
    return np.exp(-(e * e) / (sigma * sigma))


def ang_vel_z(b: RewardBatch) -> np.ndarray:
    return b.need("base_ang_vel", "ang_vel_z")[:, 2] ** 2


def ang_vel_xy(b: RewardBatch) -> np.ndarray:
    return _sq(b.need("base_ang_vel", "ang_vel_xy")[:, :2])


def torques(b: RewardBatch) -> np.ndarray:
    return _sq(b.need("tau", "torques"))


def joint_pos_deviation(b: RewardBatch) -> np.ndarray:
    return _sq(b.need("q", "joint_pos_deviation") - b.need("q_init", "joint_pos_deviation"))


def joint_vel(b: RewardBatch) -> np.ndarray:
    return _sq(b.need("qd", "joint_vel"))


def hip_deviation(b: RewardBatch) -> np.ndarray:
    hips = b.need("hip_index", "hip_deviation")
    return _sq(b.need("q", "hip_deviation")[:, hips] - b.need("q_init", "hip_deviation")[:, hips])


def foot_slip(b: RewardBatch) -> np.ndarray:
    vel = _sq(b.need("foot_vel", "foot_slip")[..., :2])  # (B, f)
    return np.sum(b.need("foot_contact", "foot_slip") * vel, axis=-1)


def foot_height(b: RewardBatch) -> np.ndarray:
    speed = np.sqrt(_sq(b.need("foot_vel", "foot_height")[..., :2]))  # (B, f)
    height = b.need("foot_pos", "foot_height")[..., 2]
    return np.sum((height - 0.1) ** 2 * np.sqrt(speed), axis=-1)


def action_rate(b: RewardBatch) -> np.ndarray:
    return _sq(b.need("action", "action_rate") - b.need("action_prev", "action_rate"))


def action_smoothness(b: RewardBatch) -> np.ndarray:
    a, a1, a2 = (b.need(k, "action_smoothness") for k in ("action", "action_prev", "action_prev2"))
    return _sq(a - 2 * a1 + a2)


def terminal(b: RewardBatch) -> np.ndarray:
    return b.need("forbidden_contact", "terminal").astype(float)


LOCOMOTION_TERMS = {
    "lin_vel_xy_tracking": (
        lin_vel_xy_tracking,
        10.0,
        "exp(-scale |v_d,xy - v_xy|^2), scale 0.8 s^2/m^2 by default",
        TrackingScaleParams,
    ),
    "ang_vel_z_tracking": (
        ang_vel_z_tracking,
        0.0,
        "exp(-scale (omega_d - omega_z)^2), scale 4 s^2/rad^2 by default",
        YawTrackingScaleParams,
    ),
    "yaw": (yaw, -10.0, "yaw_error^2 [rad^2]", NoParams),
    "heading_tracking": (
        heading_tracking,
        0.0,
        "exp(-yaw_error^2 / sigma^2), sigma 0.5 rad by default",
        HeadingTrackingParams,
    ),
    "ang_vel_z": (ang_vel_z, -0.1, "omega_z^2 [rad^2/s^2]", NoParams),
    "ang_vel_xy": (ang_vel_xy, -0.001, "|omega_xy|^2 [rad^2/s^2]", NoParams),
    "torques": (torques, -1e-4, "|tau|^2 [N^2 m^2]", NoParams),
    "joint_pos_deviation": (joint_pos_deviation, -0.005, "|q - q_init|^2 [rad^2]", NoParams),
    "joint_vel": (joint_vel, -5e-4, "|qdot|^2 [rad^2/s^2]", NoParams),
    "hip_deviation": (hip_deviation, -1.0, "sum over hips (q - q_init)^2 [rad^2]", NoParams),
    "foot_slip": (foot_slip, -0.1, "sum_i P_i |pdot_xy,i|^2, P_i foot i in contact [m^2/s^2]", NoParams),
    "foot_height": (foot_height, -1.0, "sum_i (p_z,i - 0.1)^2 |pdot_xy,i|^0.5", NoParams),
    "action_rate": (action_rate, -0.5, "|a_t - a_t-1|^2", NoParams),
    "action_smoothness": (action_smoothness, -0.5, "|a_t - 2 a_t-1 + a_t-2|^2", NoParams),
    "terminal": (terminal, -200.0, "1 where a calf or the body touches anything", NoParams),
}
"""name -> (function(batch, **params), default weight, summary, params model)"""
