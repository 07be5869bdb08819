"""The student's ray-cast depth and terrain lidar read flat ground and a step where geometry puts them."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from gaitstack import RobotDescription, build_world, get_registry
from gaitstack_tvae.onboard_rays import DepthRays, DepthRaysParams, TerrainLidar, TerrainLidarParams, depth_directions


def _world(terrains):
    robot = RobotDescription.from_folder(get_registry().get("robots", "a1").folder)
    world = build_world(robot, terrains, physics_dt=0.005, seed=0)
    data = world.make_data()
    return world, data


def _place(world, data, z: float) -> None:
    ix = world.indices
    data.qpos[ix.base_qpos : ix.base_qpos + 3] = (0.0, 0.0, z)
    data.qpos[ix.base_qpos + 3 : ix.base_qpos + 7] = (1.0, 0.0, 0.0, 0.0)
    mujoco.mj_forward(world.model, data)


def test_flat_ground_reads_zero_on_the_lidar_and_its_distance_on_the_depth():
    flat = get_registry().get("terrains", "flat")
    world, data = _world([("flat", flat.factory(flat.params()))])
    lidar = TerrainLidarParams()
    depth = DepthRaysParams(rows=6, cols=8)
    scanner, camera = TerrainLidar(lidar, world.indices.base_body), DepthRays(depth, world.indices.base_body)
    _place(world, data, lidar.nominal_height)  # the scanner (mount z 0 in the base frame) at its nominal height
    assert np.abs(scanner.read(world.model, data)).max() < 1e-6
    _place(world, data, lidar.nominal_height + 0.05)  # 5 cm higher: the ground reads 5 cm low
    assert scanner.read(world.model, data) == pytest.approx(np.full(lidar.bins, -0.05), abs=1e-6)
    # depth: the distance to the plane z = 0 along each ray from the camera (mount z 0.05 above the base)
    z_cam = lidar.nominal_height + 0.05 + depth.mount[2]
    d = depth_directions(depth)
    expected = np.where(d[:, 2] < 0, z_cam / np.maximum(-d[:, 2], 1e-9), np.inf)
    expected = np.clip(expected, depth.near, depth.far) / depth.far
    assert camera.read(world.model, data) == pytest.approx(expected, abs=1e-5)
    assert (expected < 1.0).sum() >= 12  # the lower rows see the ground within 3 m


def test_a_step_up_ahead_reads_its_height_from_its_edge_on():
    stairs = get_registry().get("terrains", "stairs")
    params = stairs.params.model_validate({"start_x": 2.0, "count": 1, "step_height": 0.1, "step_depth": 5.0})
    world, data = _world([("stairs", stairs.factory(params))])
    lidar = TerrainLidarParams()
    scanner = TerrainLidar(lidar, world.indices.base_body)
    _place(world, data, lidar.nominal_height)
    heights = scanner.read(world.model, data)
    ahead = lidar.first + lidar.spacing * np.arange(lidar.bins) + 0.2  # beams' flat-ground hits, world x
    # a beam whose flat-ground point lies before the edge (x = 2.0) sees the floor; past it, the riser (heights
    # rising with the beam) until the beam clears the edge at z = 0.1, from x_flat = 0.2 + 1.8 * 3 / 2 = 2.9 on: the top
    before, riser, top = ahead < 1.95, (ahead > 2.05) & (ahead < 2.85), ahead > 2.95
    assert np.abs(heights[before]).max() < 1e-6
    assert np.all(np.diff(heights[riser]) > 0) and 0 < heights[riser].min() and heights[riser].max() < 0.1
    assert heights[top] == pytest.approx(np.full(top.sum(), 0.1), abs=1e-6)
    assert math.isclose(float(heights.max()), 0.1, abs_tol=1e-6)
