"""Odometry: the base's own motion, integrated with the errors a legged robot's has.

Two sources (``source``):

``legs`` — leg odometry from the robot's own signals: each control tick, every foot in contact at
both ends of the step is taken as fixed on the ground, so the base moved by the opposite of the
foot's displacement relative to it, ``d p_base = -(d (p_foot - p_base))`` (world frame, planar),
averaged over those feet (the foot's offset from the base is forward kinematics of the joint
encoders and the IMU's attitude); the yaw is the IMU's: the gyro's yaw rate, with a bias and white
noise, integrated. Its errors are those of the real thing: feet that slip or are flagged in contact
while they still move, steps with no foot in stance both ticks (the base's last velocity carried
on), and the gyro's drift (the run's scale errors and yaw-rate bias below apply to it too: a
kinematic calibration and a gyro bias). ``drift`` — the model below, on the true motion.

Each ``drift`` update takes the true planar motion of the base since the last one, expressed in the base's
heading frame at the start of the step, (dx, dy) [m] and dyaw [rad], and corrupts it as wheel or leg
odometry is corrupted:

    dx' = (1 + s) dx + N(0, sigma_v dt),  dy' = (1 + s) dy + N(0, sigma_v dt)
    dyaw' = (1 + s_yaw) dyaw + b dt + N(0, sigma_w dt)

with a scale error s ~ N(0, ``scale_sigma``) and s_yaw ~ N(0, ``yaw_scale_sigma``) and a yaw-rate
bias b ~ N(0, ``yaw_bias_sigma``) [rad/s] drawn once per run (the drift), and white noise
``velocity_sigma`` [m/s] and ``yaw_rate_sigma`` [rad/s] per step. The odometry frame starts at the
robot's true start pose; only its increments reach a localiser, as in ROS (odom -> base_link).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from gaitstack import Params, RobotState
from pydantic import Field


class OdometryParams(Params):
    source: Literal["drift", "legs"] = Field(
        "drift", description="'legs': leg odometry and gyro yaw; 'drift': the true motion with modelled drift"
    )
    velocity_sigma: float = Field(0.02, ge=0, description="white velocity noise, 1 sigma [m/s]")
    yaw_rate_sigma: float = Field(0.02, ge=0, description="white yaw-rate noise, 1 sigma [rad/s]")
    scale_sigma: float = Field(0.03, ge=0, description="translation scale error per run, 1 sigma [-]")
    yaw_scale_sigma: float = Field(0.02, ge=0, description="rotation scale error per run, 1 sigma [-]")
    yaw_bias_sigma: float = Field(0.01, ge=0, description="yaw-rate bias per run, 1 sigma [rad/s]")


class Odometry:
    """``reset(pose, t, rng)``, then ``update(true_pose, t, state)`` -> the odometry pose (3,)
    (``legs`` reads only ``state``: contacts, feet, base attitude and gyro)."""

    def __init__(self, params: OdometryParams | None = None) -> None:
        self.p = params or OdometryParams()

    def reset(self, pose: np.ndarray, t: float, rng: np.random.Generator) -> None:
        self.rng = rng
        self.scale = 1.0 + rng.normal(0, self.p.scale_sigma)
        self.yaw_scale = 1.0 + rng.normal(0, self.p.yaw_scale_sigma)
        self.yaw_bias = rng.normal(0, self.p.yaw_bias_sigma)
        self._true = np.asarray(pose, float).copy()
        self.pose = self._true.copy()
        self._t = t
        self._feet: np.ndarray | None = None  # (f, 2) foot offsets from the base at the last tick [m]
        self._contact: np.ndarray | None = None
        self._velocity = np.zeros(2)  # last leg-odometry velocity, world [m/s]
        self.stance_steps = self.blind_steps = 0  # ticks with / without a foot in stance at both ends

    def update(self, true_pose: np.ndarray, t: float, state: RobotState | None = None) -> np.ndarray:
        dt = t - self._t
        if dt <= 0:
            return self.pose.copy()
        if self.p.source == "legs":
            if state is None:
                raise ValueError("leg odometry needs the robot state")
            return self._legs(state, dt, t)
        true_pose = np.asarray(true_pose, float)
        c, s = math.cos(self._true[2]), math.sin(self._true[2])
        wx, wy = true_pose[0] - self._true[0], true_pose[1] - self._true[1]
        dx, dy = c * wx + s * wy, -s * wx + c * wy  # in the heading frame at the step's start
        dyaw = math.remainder(true_pose[2] - self._true[2], 2 * math.pi)
        p, rng = self.p, self.rng
        dx = self.scale * dx + rng.normal(0, p.velocity_sigma * dt)
        dy = self.scale * dy + rng.normal(0, p.velocity_sigma * dt)
        dyaw = self.yaw_scale * dyaw + self.yaw_bias * dt + rng.normal(0, p.yaw_rate_sigma * dt)
        c, s = math.cos(self.pose[2]), math.sin(self.pose[2])
        self.pose = np.array(
            [
                self.pose[0] + c * dx - s * dy,
                self.pose[1] + s * dx + c * dy,
                math.remainder(self.pose[2] + dyaw, 2 * math.pi),
            ]
        )
        self._true, self._t = true_pose.copy(), t
        return self.pose.copy()

    def _legs(self, state: RobotState, dt: float, t: float) -> np.ndarray:
        p, rng = self.p, self.rng
        feet = np.asarray(state.foot_pos)[:, :2] - np.asarray(state.base_pos)[:2]  # (f, 2) FK offsets, world axes
        contact = np.asarray(state.foot_contact, bool)
        if self._feet is not None:
            both = contact & self._contact
            if both.any():
                move = -(feet[both] - self._feet[both]).mean(axis=0)  # the base's planar step [m]
                self._velocity = move / dt
                self.stance_steps += 1
            else:
                move = self._velocity * dt  # nothing on the ground: carry the last velocity
                self.blind_steps += 1
            # the same step in the odometry frame: rotated by the odometry's heading error
            err = self.pose[2] - state.rpy[2]
            c, s = math.cos(err), math.sin(err)
            self.pose[0] += self.scale * (c * move[0] - s * move[1])
            self.pose[1] += self.scale * (s * move[0] + c * move[1])
        yaw_rate = float(state.rotation[2] @ state.base_ang_vel)  # gyro: the body rate's world-vertical part
        dyaw = self.yaw_scale * yaw_rate * dt + self.yaw_bias * dt + rng.normal(0, p.yaw_rate_sigma * dt)
        self.pose[2] = math.remainder(self.pose[2] + dyaw, 2 * math.pi)
        self._feet, self._contact, self._t = feet, contact, t
        return self.pose.copy()
