"""Odometry with drift: the base's own motion, integrated with the errors a legged robot's has.

Each update takes the true planar motion of the base since the last one, expressed in the base's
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

import numpy as np
from gaitstack import Params
from pydantic import Field


class OdometryParams(Params):
    velocity_sigma: float = Field(0.02, ge=0, description="white velocity noise, 1 sigma [m/s]")
    yaw_rate_sigma: float = Field(0.02, ge=0, description="white yaw-rate noise, 1 sigma [rad/s]")
    scale_sigma: float = Field(0.03, ge=0, description="translation scale error per run, 1 sigma [-]")
    yaw_scale_sigma: float = Field(0.02, ge=0, description="rotation scale error per run, 1 sigma [-]")
    yaw_bias_sigma: float = Field(0.01, ge=0, description="yaw-rate bias per run, 1 sigma [rad/s]")


class Odometry:
    """``reset(pose, t, rng)``, then ``update(true_pose, t)`` -> the odometry pose (3,)."""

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

    def update(self, true_pose: np.ndarray, t: float) -> np.ndarray:
        dt = t - self._t
        if dt <= 0:
            return self.pose.copy()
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
