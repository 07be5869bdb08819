"""The heading command from the passable region.

Method (``mask_heading``): the passable mask is reduced to a path through the midpoints of its rows
(bottom to top, rows with enough passable pixels), and the yaw angle is
``a_y = atan(sum(p_ix - p_x0) / sum(p_iy - p_y0))`` over the path points p_i relative to the first,
p_0 (image x to the right, image y up the image); the yaw-rate command is its finite difference between
frames. Image right is the robot's right, so a positive ``a_y`` turns right (negative yaw).

Alternative (``ground_heading``): the centre line of the passable ground points in the robot's
heading frame — a least-squares line ``y = k x + b`` through the points' per-bin lateral medians
2-4.5 m ahead — and its angle ``atan(k)`` (metric, independent of the camera's pitch and of how
far rows are apart in the image). The band starts 2 m out because nearer, on open floor, the
camera's field of view and not the way bounds the passable ground, and its centre follows the
camera's axis (tools/scheduler/heading_table.py: from humanoid22's head camera, 0.5-3 m: 12.5 deg mean
error against 4.6 for 2-4.5 m and 8.5 for the method's mask path).
"""

from __future__ import annotations

import math

import numpy as np


def mask_heading(mask: np.ndarray, min_pixels: int = 3) -> float:
    """Yaw angle [rad] (positive: to the left) from an image passable mask (H, W) bool; 0 if empty."""
    h, w = mask.shape
    rows = np.flatnonzero(mask.sum(axis=1) >= min_pixels)[::-1]  # bottom (near) to top (far)
    if len(rows) < 2:
        return 0.0
    cols = np.array([np.flatnonzero(mask[r]).mean() for r in rows])
    px = cols - cols[0]  # to the right
    py = rows[0] - rows.astype(float)  # up the image
    if py.sum() <= 0:
        return 0.0
    return -math.atan(px.sum() / py.sum())


def ground_heading(points: np.ndarray, near: float = 2.0, far: float = 4.5, bin_size: float = 0.25) -> float:
    """Yaw angle [rad] (positive: left) of the passable ground's centre line; 0 without enough points."""
    if points is None or len(points) < 10:
        return 0.0
    x, y = points[:, 0], points[:, 1]
    keep = (x > near) & (x < far)
    x, y = x[keep], y[keep]
    edges = np.arange(near, far + bin_size, bin_size)
    centres, lateral = [], []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        sel = (x >= lo) & (x < hi)
        if sel.sum() >= 5:
            centres.append((lo + hi) / 2)
            lateral.append(float(np.median(y[sel])))
    if len(centres) < 2:
        return 0.0
    k, _ = np.polyfit(centres, lateral, 1)
    return math.atan(k)


class YawRate:
    """The yaw-rate command as the finite difference of the heading between frames [rad/s]."""

    def __init__(self) -> None:
        self._last: tuple[float, float] | None = None

    def update(self, heading: float, t: float) -> float:
        if self._last is None or t <= self._last[1]:
            self._last = (heading, t)
            return 0.0
        rate = (heading - self._last[0]) / (t - self._last[1])
        self._last = (heading, t)
        return rate
