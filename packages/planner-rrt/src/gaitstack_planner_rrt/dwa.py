"""The Dynamic Window Approach (Fox, Burgard and Thrun 1997) as a path follower.

Every step, velocities (v, w) are sampled in the dynamic window

    v in [v0 - a_v dt, v0 + a_v dt] & [v_min, v_max],   w in [w0 - a_w dt, w0 + a_w dt] & [-w_max, w_max]

each is rolled out with the unicycle model for ``horizon`` seconds, rollouts that enter a blocked
cell of the inflated grid are discarded, and the rest are scored

    G = w_heading * (1 - d(end, target) / d_max) + w_clearance * min(clearance, c_max) / c_max + w_speed * v / v_max

where the target is the point ``lookahead`` metres ahead along the global path from the robot's
closest point. No admissible rollout means the way is blocked: the caller re-plans.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from gaitstack import Params
from pydantic import Field

from gaitstack_planner_rrt.occupancy_grid import InflatedGrid


class DWAParams(Params):
    v_max: float = Field(0.4, gt=0, description="forward speed limit [m/s]")
    v_min: float = Field(0.0, description="lowest forward speed [m/s] (negative allows reversing)")
    w_max: float = Field(0.8, gt=0, description="turn-rate limit [rad/s]")
    acc_v: float = Field(0.8, gt=0, description="linear acceleration limit [m/s^2]")
    acc_w: float = Field(2.0, gt=0, description="angular acceleration limit [rad/s^2]")
    period: float = Field(0.1, gt=0, description="time between DWA steps [s] (the window is acc * period)")
    horizon: float = Field(1.5, gt=0, description="rollout length [s]")
    rollout_dt: float = Field(0.1, gt=0, description="rollout integration step [s]")
    v_samples: int = Field(7, ge=2, description="samples of v in the window")
    w_samples: int = Field(15, ge=3, description="samples of w in the window")
    weight_heading: float = Field(1.0, ge=0, description="weight of progress toward the lookahead target")
    weight_clearance: float = Field(0.3, ge=0, description="weight of clearance from obstacles")
    weight_speed: float = Field(0.3, ge=0, description="weight of forward speed")
    clearance_cap: float = Field(0.5, gt=0, description="clearance above this counts as full [m]")
    lookahead: float = Field(0.8, gt=0, description="target distance ahead along the path [m]")
    goal_tolerance: float = Field(0.15, gt=0, description="stop when the path's end is this close [m]")


@dataclass
class DWAStep:
    v: float
    w: float
    blocked: bool
    target: np.ndarray
    best_rollout: np.ndarray | None


class DWA:
    name = "dwa"

    def __init__(self, params: DWAParams | None = None) -> None:
        self.params = params or DWAParams()

    def target_on_path(self, path: np.ndarray, xy: np.ndarray) -> np.ndarray:
        """The point ``lookahead`` metres along ``path`` (k, 2) [m] past its closest point to ``xy``."""
        seg = np.diff(path, axis=0)
        lengths = np.linalg.norm(seg, axis=1)
        t = np.clip(np.einsum("ij,ij->i", xy - path[:-1], seg) / np.maximum(lengths**2, 1e-12), 0, 1)
        closest = path[:-1] + t[:, None] * seg
        k = int(np.argmin(np.linalg.norm(closest - xy, axis=1)))
        s = np.concatenate([[0.0], np.cumsum(lengths)])
        goal_s = min(s[k] + t[k] * lengths[k] + self.params.lookahead, s[-1])
        j = int(np.clip(np.searchsorted(s, goal_s, side="right") - 1, 0, len(seg) - 1))
        frac = 0.0 if lengths[j] <= 0 else (goal_s - s[j]) / lengths[j]
        return path[j] + min(frac, 1.0) * seg[j]

    def step(self, grid: InflatedGrid, pose: np.ndarray, v0: float, w0: float, path: np.ndarray) -> DWAStep:
        """One DWA step from ``pose`` (x, y, yaw) [m, rad] at velocity (v0, w0)."""
        p = self.params
        vs = np.linspace(max(p.v_min, v0 - p.acc_v * p.period), min(p.v_max, v0 + p.acc_v * p.period), p.v_samples)
        ws = np.linspace(max(-p.w_max, w0 - p.acc_w * p.period), min(p.w_max, w0 + p.acc_w * p.period), p.w_samples)
        v, w = (a.ravel() for a in np.meshgrid(vs, ws))  # (S,)
        steps = max(int(round(p.horizon / p.rollout_dt)), 1)
        t = np.arange(1, steps + 1) * p.rollout_dt  # (T,)
        yaw = pose[2] + w[:, None] * t[None, :]  # (S, T)
        # exact unicycle integration for constant (v, w)
        small = np.abs(w) < 1e-6
        w_safe = np.where(small, 1.0, w)[:, None]
        x = np.where(
            small[:, None],
            pose[0] + v[:, None] * np.cos(pose[2]) * t,
            pose[0] + v[:, None] / w_safe * (np.sin(yaw) - np.sin(pose[2])),
        )
        y = np.where(
            small[:, None],
            pose[1] + v[:, None] * np.sin(pose[2]) * t,
            pose[1] - v[:, None] / w_safe * (np.cos(yaw) - np.cos(pose[2])),
        )
        uv = grid.grid.world_to_grid(np.stack([x, y], axis=-1))  # (S, T, 2)
        free = grid.is_free_uv(uv).all(axis=1)
        target = self.target_on_path(path, pose[:2])
        if np.hypot(*(path[-1] - pose[:2])) <= p.goal_tolerance:
            return DWAStep(0.0, 0.0, False, target, None)  # arrived: stand still
        if not free.any():
            return DWAStep(0.0, 0.0, True, target, None)
        clearance = np.minimum(grid.clearance_uv(uv).min(axis=1) - grid.radius, p.clearance_cap)
        d_end = np.hypot(x[:, -1] - target[0], y[:, -1] - target[1])
        d_max = max(float(d_end[free].max()), 1e-6)
        score = (
            p.weight_heading * (1 - d_end / d_max)
            + p.weight_clearance * np.clip(clearance, 0, None) / p.clearance_cap
            + p.weight_speed * v / p.v_max
        )
        score[~free] = -np.inf
        best = int(np.argmax(score))
        return DWAStep(float(v[best]), float(w[best]), False, target, np.stack([x[best], y[best]], axis=-1))
