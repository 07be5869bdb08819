"""Seeded generated occupancy maps for tests and benchmarks (no data files needed)."""

from __future__ import annotations

import numpy as np

from gaitstack_planner_rrt.occupancy_grid import OccupancyGrid


def random_rooms_map(
    rng: np.random.Generator, rows: int = 200, cols: int = 200, n_boxes: int = 25, resolution: float = 0.05
) -> OccupancyGrid:
    """A walled rectangle with ``n_boxes`` random axis-aligned blocks (ROS values, row 0 at the bottom)."""
    data = np.zeros((rows, cols), dtype=np.int8)
    data[[0, -1], :] = 100
    data[:, [0, -1]] = 100
    for _ in range(n_boxes):
        h, w = rng.integers(4, max(rows // 5, 5)), rng.integers(4, max(cols // 5, 5))
        r, c = rng.integers(1, rows - h - 1), rng.integers(1, cols - w - 1)
        data[r : r + h, c : c + w] = 100
    return OccupancyGrid(data, resolution, (0.0, 0.0, 0.0), source="generated")
