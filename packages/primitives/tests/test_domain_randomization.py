"""Domain randomisation of the training environment: each piece does what it says, within its
ranges, and a randomised batch resumes exactly."""

from __future__ import annotations

import numpy as np
import pytest
from gaitstack_primitives.env_params import LocomotionEnvParams
from gaitstack_primitives.locomotion_batch import LocomotionBatch


def batch(n: int = 4, seed: int = 0, **randomization) -> LocomotionBatch:
    b = LocomotionBatch(LocomotionEnvParams(robot="aliengo", randomization=randomization), n, seed)
    b.reset()
    return b


def test_off_by_default_one_shared_model_and_no_random_draws():
    """Off (the default), the randomiser leaves the model shared and never touches the generator, so
    runs made before it existed replay unchanged: a generator that raises on any use goes through."""

    class NoDraws:
        def __getattr__(self, name):
            raise AssertionError(f"the randomiser drew from the generator ({name})")

    plain = batch()
    r = plain.randomizer
    assert r.models is None and all(m is plain.model for m in r.step_models)
    obs = np.ones((4, plain.obs_spec.size))
    actions = np.full((4, plain.n), 0.3)
    r.reset(np.arange(4), NoDraws(), plain.ix.base_body, plain.ix.actuators)
    assert not r.push(plain.datas, plain.ix.base_dof, plain.control_dt, NoDraws()).any()
    assert r.noisy(obs, NoDraws()) is obs and r.delayed(actions) is actions
    assert r.get_state() == {}


def test_friction_mass_and_strength_are_drawn_per_episode_into_each_environments_model():
    b = batch(friction_range=(0.3, 1.2), added_mass_range=(-1.0, 3.0), motor_strength_range=(0.8, 1.2))
    r, base, body, act = b.randomizer, b.model, b.ix.base_body, b.ix.actuators
    assert len(r.models) == 4 and len(set(np.round(r.friction, 6))) == 4
    for i, m in enumerate(r.models):
        assert 0.3 <= r.friction[i] <= 1.2 and np.all(m.geom_friction[:, 0] == r.friction[i])
        assert m.body_mass[body] == pytest.approx(base.body_mass[body] + r.added_mass[i])
        assert np.allclose(m.actuator_gainprm[act, 0], base.actuator_gainprm[act, 0] * r.strength[i])
        assert np.allclose(m.actuator_biasprm[act, 2], base.actuator_biasprm[act, 2] * r.strength[i])  # damping too
    before = r.friction.copy()
    b.reset(np.array([True, False, False, False]))
    assert r.friction[0] != before[0] and np.array_equal(r.friction[1:], before[1:])


def test_a_heavier_base_sits_lower_on_the_same_pd():
    light, heavy = batch(2, added_mass_range=(0.0, 0.0)), batch(2, added_mass_range=(15.0, 15.0))
    zero = np.zeros((2, light.n))
    for _ in range(50):
        light.step(zero), heavy.step(zero)
    z = light.ix.base_qpos + 2
    assert heavy.qpos[0, z] < light.qpos[0, z] - 0.005


def test_pushes_kick_the_base_sideways_at_their_interval():
    b = batch(2, push_interval_s=0.1, push_velocity=1.0)
    b.randomizer.push_clock[:] = [0.01, 10.0]  # env 0 is due in the next step, env 1 not for 10 s
    v0 = b.datas[0].qvel[b.ix.base_dof : b.ix.base_dof + 2].copy()
    pushed = b.randomizer.push(b.datas, b.ix.base_dof, b.control_dt, b.rng)
    assert pushed.tolist() == [True, False]
    kick = b.datas[0].qvel[b.ix.base_dof : b.ix.base_dof + 2] - v0
    assert 0 < np.linalg.norm(kick) <= 1.0 and b.randomizer.push_clock[0] == pytest.approx(0.01 - 0.02 + 0.1)


def test_observation_noise_stays_within_each_blocks_level_and_spares_commands_and_actions():
    b = batch(64, noise_scale=1.0)
    clean = b.observe()
    noisy = b.randomizer.noisy(clean, b.rng)
    start = 0
    for name, size in b.obs_spec.blocks.items():
        diff = np.abs(noisy - clean)[:, start : start + size]
        level = {"joint_pos": 0.01, "joint_vel": 1.5, "base_ang_vel": 0.2, "gravity": 0.05, "base_lin_vel": 0.1}.get(
            name, {"base_height": 0.02}.get(name, 0.0)
        )
        assert diff.max() <= level + 1e-12, name
        if level:
            assert diff.max() > 0.5 * level, name  # the noise is there
        start += size


def test_latency_applies_each_action_one_control_step_late():
    b = batch(1, action_delay=1)
    a = np.full((1, b.n), 0.5)
    b.step(a)
    first = b.datas[0].ctrl[b.ix.actuators].copy()
    b.step(np.zeros((1, b.n)))
    second = b.datas[0].ctrl[b.ix.actuators].copy()
    assert np.allclose(first, b.q_default)  # a zero action in the pipe at the start
    assert np.allclose(second, b.q_default + b.p.action_scale * 0.5)


def test_a_randomised_batch_resumes_exactly():
    options = dict(
        friction_range=(0.3, 1.2), added_mass_range=(0.0, 3.0), push_interval_s=0.2, action_delay=1, noise_scale=0.5
    )
    a, b = batch(3, seed=5, **options), batch(3, seed=9, **options)
    rng = np.random.default_rng(0)
    for _ in range(7):
        a.step(rng.uniform(-0.3, 0.3, (3, a.n)))
    b.set_state(a.get_state())
    b.rng.bit_generator.state = a.rng.bit_generator.state
    act = rng.uniform(-0.3, 0.3, (3, a.n))
    oa, ob = a.step(act)[0], b.step(act)[0]
    assert np.array_equal(oa, ob) and np.array_equal(a.randomizer.friction, b.randomizer.friction)


def test_plane_commands_cover_every_direction_and_some_standstills():
    params = LocomotionEnvParams(
        robot="aliengo",
        commands={"mode": "plane", "vx_range": (-1.0, 1.5), "vy_range": (-0.6, 0.6), "yaw_rate_range": (-1.0, 1.0)},
    )
    b = LocomotionBatch(params, 256, 0)
    b.reset()
    table = b.commands.table.reshape(-1, 3)
    moving = table[np.any(table != 0, axis=1)]
    assert moving[:, 0].min() < -0.9 and moving[:, 0].max() > 1.4
    assert moving[:, 1].min() < -0.55 and moving[:, 1].max() > 0.55
    assert moving[:, 2].min() < -0.95 and moving[:, 2].max() > 0.95
    assert 0.05 < 1 - len(moving) / len(table) < 0.15  # about standing_share of the segments stand
    assert np.all(b.command == b.commands.at(np.zeros(256)))
