"""Velocity-command schedules for training episodes (see :class:`~.env_params.CommandParams`)."""

from __future__ import annotations

import numpy as np

from gaitstack_primitives.env_params import CommandParams


class CommandSchedule:
    """Per environment: (segments, 3) commands drawn at reset; ``at(t)`` picks the segment."""

    def __init__(self, params: CommandParams, batch: int) -> None:
        self.p = params
        self.table = np.zeros((batch, 5, 3))
        self.vx_scale = 1.0  # drawn forward speeds are scaled by it (a reference curriculum's blend_commands)

    def reset(self, index: np.ndarray, rng: np.random.Generator) -> None:
        if self.p.mode == "fixed":
            self.table[index] = np.asarray(self.p.fixed)
            return
        self._draw(index, rng)
        self.table[index, :, 0] *= self.vx_scale

    def _draw(self, index: np.ndarray, rng: np.random.Generator) -> None:
        p, k = self.p, len(index)
        if p.mode == "uniform":
            segs = np.zeros((k, 5, 3))  # five segments of segment_s, each its own (vx, 0, yaw rate)
            segs[:, :, 0] = rng.uniform(*p.vx_range, (k, 5))
            segs[:, :, 2] = rng.uniform(*p.yaw_rate_range, (k, 5))
            self.table[index] = segs
            return
        if p.mode == "plane":
            segs = np.zeros((k, 5, 3))  # five segments, each its own (vx, vy, yaw rate) over the plane
            segs[:, :, 0] = rng.uniform(*p.vx_range, (k, 5))
            segs[:, :, 1] = rng.uniform(*p.vy_range, (k, 5))
            segs[:, :, 2] = rng.uniform(*p.yaw_rate_range, (k, 5))
            segs[rng.random((k, 5)) < p.standing_share] = 0.0
            self.table[index] = segs
            return
        vx = rng.uniform(*p.vx_range, k)
        vy = rng.uniform(*p.vy_range, k) * rng.choice([-1.0, 1.0], k)
        segs = np.zeros((k, 5, 3))  # standing, forward, lateral, diagonal, standing
        segs[:, 1, 0] = vx
        segs[:, 2, 1] = vy
        segs[:, 3, 0], segs[:, 3, 1] = vx * 0.7, vy * 0.7
        self.table[index] = segs

    def at(self, t: np.ndarray) -> np.ndarray:
        """(B, 3) commands at episode times t (B,) [s]."""
        if self.p.mode == "fixed":
            return self.table[:, 0].copy()
        seg = np.minimum((t // self.p.segment_s).astype(int), 4)
        return self.table[np.arange(len(t)), seg]
