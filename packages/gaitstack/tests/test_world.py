"""Terrain features compile, and their height_at agrees with the compiled geometry (ray casts)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from gaitstack.robot import RobotDescription, RobotParams
from gaitstack.world.box_obstacle import BoxObstacle, BoxParams
from gaitstack.world.builder import build_world
from gaitstack.world.flat import FlatGround, FlatParams
from gaitstack.world.heightfield import Heightfield, HeightfieldParams
from gaitstack.world.overhead_bar import OverheadBar, OverheadBarParams
from gaitstack.world.slope import Slope, SlopeParams
from gaitstack.world.stairs import Stairs, StairsParams


def ray_height(world, x: float, y: float, top: float = 5.0) -> float:
    """Surface height at (x, y) from a downward ray that ignores the robot."""
    data = mujoco.MjData(world.model)
    mujoco.mj_forward(world.model, data)
    geomid = np.zeros(1, dtype=np.int32)
    robot_body = world.indices.base_body
    # bodyexclude skips the robot's base body; its legs are far away at x = 0 when we cast elsewhere
    dist = mujoco.mj_ray(world.model, data, np.array([x, y, top]), np.array([0, 0, -1.0]), None, 1, robot_body, geomid)
    return top - dist if dist >= 0 else -math.inf


CASES = [
    ("slope-up", Slope(SlopeParams(angle=15, start_x=1.0, length=2.0, plateau=1.0))),
    ("slope-down", Slope(SlopeParams(angle=12, start_x=1.0, length=2.0, plateau=1.0, direction="down"))),
    ("stairs-up", Stairs(StairsParams(step_height=0.08, step_depth=0.3, count=4, start_x=1.0))),
    ("stairs-down", Stairs(StairsParams(step_height=0.1, step_depth=0.25, count=3, start_x=1.0, direction="down"))),
    ("box", BoxObstacle(BoxParams(position=(2.0, 0.5), size=(0.6, 0.4, 0.3), yaw=30))),
    (
        "waves",
        Heightfield(
            HeightfieldParams(
                mode="waves",
                center=(3, 0),
                size=(4, 4),
                resolution=0.02,
                amplitude=0.04,
                wavelength_x=1.0,
                wavelength_y=2.0,
            )
        ),
    ),
    (
        "rough",
        Heightfield(HeightfieldParams(mode="rough", center=(3, 0), size=(4, 4), resolution=0.05, amplitude=0.03)),
    ),
]


@pytest.mark.parametrize("label,terrain", CASES, ids=[c[0] for c in CASES])
def test_height_at_matches_ray_casts(testbot_folder, label, terrain):
    robot = RobotDescription.from_folder(testbot_folder)
    world = build_world(robot, [("flat", FlatGround(FlatParams())), (label, terrain)], seed=3)
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(200):
        x, y = rng.uniform(0.6, 4.8), rng.uniform(-0.9, 0.9)
        expected = world.ground_height(x, y)
        measured = ray_height(world, x, y)
        # skip points within 2 mm of a vertical edge, where either side is right
        if any(abs(world.ground_height(x + dx, y) - expected) > 0.01 for dx in (-2e-3, 2e-3)):
            continue
        tolerance = {"waves": 2e-3, "rough": 5e-3}.get(label, 1e-6)  # bilinear vs triangles
        assert measured == pytest.approx(expected, abs=tolerance), (label, x, y)
        checked += 1
    assert checked > 100


def test_overhead_bar_leaves_clearance(testbot_folder):
    robot = RobotDescription.from_folder(testbot_folder)
    bar = OverheadBar(OverheadBarParams(x=2.0, clearance=0.22, thickness=0.05))
    world = build_world(robot, [("flat", FlatGround(FlatParams())), ("bar", bar)])
    assert ray_height(world, 2.0, 0.0) == pytest.approx(0.27)  # top of the bar seen from above
    data = mujoco.MjData(world.model)
    mujoco.mj_forward(world.model, data)
    up = mujoco.mj_ray(
        world.model, data, np.array([2.0, 0.0, 0.01]), np.array([0, 0, 1.0]), None, 1, -1, np.zeros(1, dtype=np.int32)
    )
    assert up == pytest.approx(0.21)  # underside at the clearance
    assert world.ground_height(2.0, 0.0) == 0.0


def test_flat_friction_is_the_contact_friction(testbot_folder):
    robot = RobotDescription.from_folder(testbot_folder)
    world = build_world(robot, [("flat", FlatGround(FlatParams(friction=0.05)))])
    data = world.make_data()
    for _ in range(300):
        mujoco.mj_step(world.model, data)
    assert data.ncon > 0
    assert np.allclose(data.contact.friction[: data.ncon, 0], 0.05)


def test_spawn_height_follows_terrain(testbot_folder):
    robot = RobotDescription.from_folder(testbot_folder)
    stairs = Stairs(StairsParams(step_height=0.1, count=3, start_x=-0.5, step_depth=0.3, landing=2.0))
    world = build_world(
        robot,
        [("flat", FlatGround(FlatParams())), ("stairs", stairs)],
        robot_params=RobotParams(base_position=(0.5, 0.0)),
    )
    assert world.initial_qpos[2] == pytest.approx(0.3 + robot.nominal_base_height)


def test_broken_mjcf_is_a_clear_error(tmp_path, testbot_folder):
    from gaitstack.errors import RobotModelError

    for name in ("robot.toml", "README.md"):
        (tmp_path / name).write_text((testbot_folder / name).read_text())
    (tmp_path / "testbot.xml").write_text("<mujoco><worldbody><body><geom type='nosuch'/></body></worldbody></mujoco>")
    robot = RobotDescription.from_folder(tmp_path)
    with pytest.raises(RobotModelError, match="MJCF does not compile"):
        build_world(robot, [("flat", FlatGround(FlatParams()))])


def test_terrain_contacts_are_recorded_per_feature(testbot, manifest_text):
    """The robot stands on the plane (feature 0) and never touches a box far away (feature 1)."""
    from gaitstack import api

    text = manifest_text(terrain='[{ name = "flat" }, { name = "box", params = { position = [3.0, 0.0] } }]')
    rec = api.run(api.loads_manifest(text), write=False).recording
    assert rec.terrain_contact.shape == (rec.n, 2)
    assert rec.terrain_contact[-1, 0] and not rec.terrain_contact[:, 1].any()


def test_a_static_prism_is_its_polygon_over_vertical_walls():
    """A ramp face (a trapezoid rising 0.3 m over 1 m in x) on walls down to z = -0.1: rays from above meet its plane,
    rays beside it miss it (its walls are vertical: nothing leans out over the neighbouring ground)."""
    from gaitstack import add_static_prism

    spec = mujoco.MjSpec()
    top = np.array([[0.0, -0.5, 0.0], [1.0, -1.0, 0.3], [1.0, 1.0, 0.3], [0.0, 0.5, 0.0]])
    add_static_prism(spec, "face", top, -0.1, 1.0)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    geom = np.zeros(1, np.int32)
    down = np.array([0.0, 0.0, -1.0])
    for x, y in [(0.2, 0.0), (0.5, 0.6), (0.9, -0.9), (0.7, 0.0)]:
        hit = 5.0 - mujoco.mj_ray(model, data, np.array([x, y, 5.0]), down, None, 1, -1, geom)
        assert hit == pytest.approx(0.3 * x, abs=1e-6)
    for x, y in [(1.02, 0.0), (0.1, 0.6), (-0.05, 0.0)]:  # past the high edge, outside the slanted sides, before it
        assert mujoco.mj_ray(model, data, np.array([x, y, 5.0]), down, None, 1, -1, geom) == -1
