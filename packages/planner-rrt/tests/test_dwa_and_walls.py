from __future__ import annotations

import numpy as np
import pytest
from gaitstack_planner_rrt.dwa import DWA, DWAParams
from gaitstack_planner_rrt.occupancy_grid import OccupancyGrid
from gaitstack_planner_rrt.occupancy_map_terrain import merge_rectangles


def corridor(blocked_ahead: bool = False) -> OccupancyGrid:
    data = np.zeros((40, 100), dtype=np.int8)  # 5 m x 2 m at 0.05 m
    data[[0, -1], :] = 100
    if blocked_ahead:
        data[:, 30] = 100
    return OccupancyGrid(data, 0.05, (0.0, 0.0, 0.0))


def test_dwa_follows_a_straight_path_and_respects_limits():
    grid = corridor().inflate(0.2)
    dwa = DWA(DWAParams())
    pose, v, w = np.array([0.5, 1.0, 0.3]), 0.0, 0.0
    path = np.array([[0.5, 1.0], [4.5, 1.0]])
    for _ in range(40):
        step = dwa.step(grid, pose, v, w, path)
        assert not step.blocked
        assert abs(step.v - v) <= dwa.params.acc_v * dwa.params.period + 1e-9
        assert abs(step.w - w) <= dwa.params.acc_w * dwa.params.period + 1e-9
        v, w = step.v, step.w
        pose = pose + dwa.params.period * np.array([v * np.cos(pose[2]), v * np.sin(pose[2]), w])
        assert grid.is_free_uv(grid.grid.world_to_grid(pose[:2]))
    assert pose[0] > 1.5 and abs(pose[1] - 1.0) < 0.15 and abs(pose[2]) < 0.2


def test_dwa_reports_a_blocked_way():
    grid = corridor(blocked_ahead=True).inflate(0.2)
    dwa = DWA(DWAParams())
    step = dwa.step(grid, np.array([1.15, 1.0, 0.0]), 0.4, 0.0, np.array([[0.5, 1.0], [4.5, 1.0]]))
    assert step.blocked and step.v == 0.0


@pytest.mark.parametrize("seed", range(5))
def test_wall_rectangles_cover_exactly_the_occupied_cells(seed):
    mask = np.random.default_rng(seed).random((30, 40)) < 0.3
    mask[5:15, 10:30] = True
    rects = merge_rectangles(mask)
    cover = np.zeros(mask.shape, dtype=int)
    for r0, c0, r1, c1 in rects:
        cover[r0:r1, c0:c1] += 1
    assert (cover == mask.astype(int)).all()  # every occupied cell once, nothing else
    assert len(rects) < mask.sum()
