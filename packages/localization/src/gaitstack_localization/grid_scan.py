"""Laser scans simulated on an occupancy grid (no physics): for filter tests and benchmarks.

Rays are marched from the pose in steps of a quarter cell; a beam's range is the first step whose
cell is occupied or off the map (``inf`` beyond ``range_max``). Vectorised over beams and steps:
(beams x steps) cell look-ups per scan.
"""

from __future__ import annotations

import numpy as np


def grid_scan(
    occupied: np.ndarray,
    resolution: float,
    pose: np.ndarray,
    angles: np.ndarray,
    range_max: float = 10.0,
    origin: tuple[float, float] = (0.0, 0.0),
) -> np.ndarray:
    """Ranges (m,) [m] of beams at ``angles`` (m,) [rad, robot frame] from ``pose`` (x, y, yaw) on
    ``occupied`` (rows, cols) bool, row 0 at y = origin[1]."""
    steps = np.arange(0.0, range_max, resolution / 4)
    heading = pose[2] + np.asarray(angles, float)
    xs = pose[0] - origin[0] + steps[None, :] * np.cos(heading)[:, None]
    ys = pose[1] - origin[1] + steps[None, :] * np.sin(heading)[:, None]
    col, row = np.floor(xs / resolution).astype(int), np.floor(ys / resolution).astype(int)
    rows, cols = occupied.shape
    inside = (row >= 0) & (row < rows) & (col >= 0) & (col < cols)
    blocked = ~inside | occupied[row.clip(0, rows - 1), col.clip(0, cols - 1)]
    first = blocked.argmax(axis=1)
    return np.where(blocked.any(axis=1), steps[first], np.inf)


def walled_room(size: int = 40, resolution: float = 0.25, seed: int = 0) -> tuple[np.ndarray, np.ndarray, float]:
    """A walled square room of ``size`` x ``size`` cells with six 2 x 2-cell pillars at seeded places:
    (occupied, free, resolution), the filter's test map."""
    occupied = np.zeros((size, size), bool)
    occupied[[0, -1], :] = occupied[:, [0, -1]] = True
    rng = np.random.default_rng(seed)
    for _ in range(6):
        r, c = rng.integers(5, size - 7, 2)
        occupied[r : r + 2, c : c + 2] = True
    return occupied, ~occupied, resolution
