"""The curriculum-grid terrain (its tiles' shapes) and the curriculum's level rule."""

from __future__ import annotations

import math

import numpy as np
import pytest
from gaitstack.errors import GaitstackError
from gaitstack_primitives.curriculum_grid import TYPES, CurriculumGrid, CurriculumGridParams
from gaitstack_primitives.env_params import LocomotionEnvParams
from gaitstack_primitives.locomotion_batch import LocomotionBatch

GRID = {"name": "curriculum-grid", "params": {"levels": 5, "tile": 6.0, "resolution": 0.05}}


def test_the_tiles_have_their_shapes_and_the_hardest_level_its_sizes():
    grid = CurriculumGrid(CurriculumGridParams(levels=5, tile=6.0))
    grid.heights(np.random.default_rng(0))
    top = 4  # hardest level
    t = {k: grid.params.types.index(k) for k in grid.params.types}
    cx, cy = grid.spawn_point(top, t["slope-up"])
    h0 = grid.height_at(cx, cy)
    assert grid.height_at(cx + 1.0, cy) == pytest.approx(h0, abs=1e-9)  # the platform is flat
    rise = grid.height_at(cx + 2.5, cy) - grid.height_at(cx + 1.5, cy)
    assert rise == pytest.approx(math.tan(math.radians(20.0)), rel=0.02)  # 20 deg over 1 m
    cx, cy = grid.spawn_point(top, t["stairs-down"])
    profile = np.array([grid.height_at(cx + d, cy) for d in np.arange(1.0, 2.95, 0.05)])  # on the grid nodes
    drops = -np.diff(profile)
    assert drops.max() == pytest.approx(0.10, abs=0.002) and drops.min() > -1e-9  # 10 cm steps, going down
    cx, cy = grid.spawn_point(0, t["slope-up"])
    assert abs(grid.height_at(cx + 2.5, cy) - grid.height_at(cx, cy)) < 1e-9  # level 0 is flat
    cx, cy = grid.spawn_point(top, t["rough"])
    patch = [grid.height_at(cx + dx, cy + dy) for dx in np.linspace(-2.5, 2.5, 40) for dy in np.linspace(-2.5, 2.5, 40)]
    assert 0.03 < np.ptp(patch) <= 0.05 + 1e-9
    cx, cy = grid.spawn_point(top, t["hurdles"])  # bars of 12 cm, 0.1 m wide, every 1 m from 0.5 m off the platform
    profile = np.array([grid.height_at(cx + d, cy) for d in np.arange(1.0, 2.95, 0.05)]) - grid.height_at(cx, cy)
    assert profile.max() == pytest.approx(0.12, abs=1e-6) and profile.min() == pytest.approx(0.0, abs=1e-9)
    on = np.arange(1.0, 2.95, 0.05)[profile > 0.06]
    assert 1.4 < on.min() < 1.6 and np.all((np.abs(on - 1.55) < 0.1) | (np.abs(on - 2.55) < 0.1))


def test_the_solid_surface_is_the_same_terrain_as_the_heightfields():
    """surface = "geoms": rays straight down onto the boxes and prisms meet the tiles' height function wherever it is
    smooth (away from stair edges and tile borders, where the lookup interpolates across a cell), on every solid type
    and level; rough tiles stay heightfields."""
    import mujoco

    types = ("flat", "slope-up", "slope-down", "stairs-up", "stairs-down", "rough")
    grid = CurriculumGrid(CurriculumGridParams(types=types, levels=3, tile=6.0, surface="geoms"))
    spec = mujoco.MjSpec()
    grid.add_to(spec, np.random.default_rng(0), "g_")
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    kinds = [mujoco.mjtGeom(t).name for t in model.geom_type]
    assert kinds.count("mjGEOM_HFIELD") == 3 and kinds.count("mjGEOM_MESH") > 40  # rough only; prisms for the rest
    rng = np.random.default_rng(1)
    geom = np.zeros(1, np.int32)
    checked = 0
    for level in range(3):
        for t in range(len(types) - 1):
            cx, cy = grid.spawn_point(level, t)
            for u, v in rng.uniform(-2.9, 2.9, (40, 2)):
                x, y = cx + u, cy + v
                s = max(max(abs(u), abs(v)) - grid.params.platform / 2, 0.0)
                if abs(abs(u) - abs(v)) < 0.05 or min(s % 0.3, 0.3 - s % 0.3) < 0.06:
                    continue  # a diagonal seam or a stair edge
                top = 5.0 - mujoco.mj_ray(
                    model, data, np.array([x, y, 5.0]), np.array([0.0, 0.0, -1.0]), None, 1, -1, geom
                )
                assert top == pytest.approx(grid.height_at(x, y), abs=2e-3), (types[t], level, u, v)
                checked += 1
    assert checked > 300


def test_unknown_types_are_refused():
    with pytest.raises(GaitstackError, match="unknown terrain types.*gravel"):
        CurriculumGrid(CurriculumGridParams(types=("flat", "gravel")))


def curriculum_batch(n: int = 12, **curriculum) -> LocomotionBatch:
    params = LocomotionEnvParams(robot="aliengo", terrain=[GRID], curriculum=curriculum, commands={"mode": "fixed"})
    b = LocomotionBatch(params, n, 0)
    b.reset()
    return b


def test_episodes_start_on_their_tiles_platform_and_levels_follow_the_distance_walked():
    b = curriculum_batch(start_level_max=2)
    assert set(b.level) <= {0, 1, 2} and len(set(b.terrain_type)) == len(TYPES)
    for i in range(len(b.level)):
        cx, cy = b.grid.spawn_point(int(b.level[i]), int(b.terrain_type[i]))
        assert np.abs(b.spawn_xy[i] - (cx, cy)).max() <= 0.5
        assert np.abs(b.qpos[i, :2] - b.spawn_xy[i]).max() < 1e-9
    b.level[:4] = 2  # room to move either way
    b.steps[:] = b.max_steps  # whole episodes
    b.commanded_m[:] = 2.0
    b.steps[3], b.commanded_m[3] = b.max_steps // 2, 1.0  # half an episode, then a fall
    speed = float(np.linalg.norm(b.command[3, :2]))
    xy = b.qpos[:, :2]
    xy[0] = b.spawn_xy[0] + (3.5, 0.0)  # past half a tile (3 m): up
    xy[1] = b.spawn_xy[1] + (0.2, 0.0)  # under half the 2 m asked for: down
    xy[2] = b.spawn_xy[2] + (1.5, 0.0)  # in between: stays
    # the 1 m asked for until the fall walked, but not half of what the whole episode asked for: down
    xy[3] = b.spawn_xy[3] + (1.0, 0.0)
    assert speed * b.max_steps // 2 * b.control_dt > 1.0
    b._next_levels(np.arange(4))
    assert list(b.level[:4]) == [3, 1, 2, 1]


def test_a_curriculum_without_its_grid_is_a_clear_error():
    with pytest.raises(GaitstackError, match="needs one curriculum-grid terrain"):
        LocomotionBatch(LocomotionEnvParams(robot="aliengo", curriculum={}), 2, 0)


def test_the_level_travels_with_the_resumable_state():
    a, b = curriculum_batch(4, start_level_max=3), curriculum_batch(4)
    b.set_state(a.get_state())
    assert np.array_equal(a.level, b.level) and np.array_equal(a.spawn_xy, b.spawn_xy)


def test_evaluations_on_a_curriculum_start_the_same_every_time():
    """The evaluation environments rewind before each evaluation: the same starts and the same levels,
    although their episodes ended (which, without the rewind, moves the levels at the next reset)."""
    from gaitstack_primitives.policy_evaluation import evaluate_policy
    from gaitstack_primitives.sb3_vec_env import LocomotionVecEnv

    params = LocomotionEnvParams(
        robot="aliengo", terrain=[GRID], curriculum={"start_level_max": 2}, commands={"mode": "fixed"}, episode_s=0.5
    )
    env = LocomotionVecEnv(params, 6, 3)

    class StandStill:
        def predict(self, obs, deterministic):
            return np.zeros((len(obs), env.batch.n)), None

    class NoNormaliser:
        norm_obs = False

    levels = env.batch.level.copy()
    first = evaluate_policy(StandStill(), NoNormaliser(), env, 3, env.batch.max_steps)
    env.batch.level[:] = 4  # as if the environments had climbed
    second = evaluate_policy(StandStill(), NoNormaliser(), env, 3, env.batch.max_steps)
    assert first == second
    env.batch.rewind(3)
    assert np.array_equal(env.batch.level, levels)


def test_evaluation_reports_the_yaw_rate_error_against_the_raw_command():
    """A robot that stands still under a (0.4, 0, 0.5) command misses 0.4 m/s and 0.5 rad/s on every step."""
    from gaitstack_primitives.policy_evaluation import evaluate_policy
    from gaitstack_primitives.sb3_vec_env import LocomotionVecEnv

    fixed = {"mode": "fixed", "fixed": (0.4, 0.0, 0.5)}
    env = LocomotionVecEnv(LocomotionEnvParams(robot="aliengo", commands=fixed, heading_gain=1.0, episode_s=0.5), 2, 0)

    class StandStill:
        def predict(self, obs, deterministic):
            return np.zeros((len(obs), env.batch.n)), None

    class NoNormaliser:
        norm_obs = False

    metrics = evaluate_policy(StandStill(), NoNormaliser(), env, 3, env.batch.max_steps)
    assert metrics["yaw_rate_error"] == pytest.approx(0.5, abs=0.05)
    assert metrics["vx_error"] == pytest.approx(0.4, abs=0.1)  # it settles a little as it stands


def test_batched_ground_heights_equal_the_pointwise_ones():
    """The batch reads base heights with one vectorised lookup per terrain: the same numbers as ground_height."""
    b = curriculum_batch(4)
    rng = np.random.default_rng(0)
    x = rng.uniform(-2.0, 5 * 6.0 + 2.0, 300)  # some points off the grid
    y = rng.uniform(-2.0, len(TYPES) * 6.0 + 2.0, 300)
    pointwise = np.array([b.world.ground_height(float(u), float(v)) for u, v in zip(x, y, strict=True)])
    assert np.array_equal(b.world.ground_heights(x, y), pointwise)
    assert np.ptp(pointwise) > 0.05  # the points do cross the grid's features


def test_the_height_scan_sees_the_stairs_ahead_and_turns_with_the_heading():
    from gaitstack_primitives.observation import height_scan, scan_points

    params = LocomotionEnvParams(
        robot="aliengo", terrain=[GRID], curriculum={}, commands={"mode": "fixed"}, height_scan={"spacing": 0.1}
    )
    b = LocomotionBatch(params, 1, 0)
    obs = b.reset()
    blocks = b.obs_spec.blocks
    assert blocks["height_scan"] == 12 * 7 and obs.shape[1] == b.obs_spec.size
    t = b.grid.params.types.index("stairs-up")
    cx, cy = b.grid.spawn_point(4, t)  # hardest stairs: 10 cm risers from the platform's edge (1 m off the centre)
    points = scan_points((0.0, 2.0), (0.0, 0.0), 0.5)  # 0, 0.5, 1.0, 1.5, 2.0 m ahead
    base = np.array([[cx, cy, 0.5 + b.world.ground_height(cx, cy)]])
    ahead = height_scan(b.world, base, np.zeros(1), points)[0]
    assert ahead[0] == pytest.approx(0.5) and ahead[1] == pytest.approx(0.5)  # on the platform
    # 0.5 and 1.0 m past the edge: 1 and 3 treads of 0.3 m up (0.1 and 0.3 m)
    assert ahead[3] == pytest.approx(0.4, abs=1e-6) and ahead[4] == pytest.approx(0.2, abs=1e-6)
    turned = height_scan(b.world, base, np.array([np.pi / 2]), points)[0]  # facing +y: the same pyramid
    assert np.allclose(turned, ahead, atol=1e-6)
