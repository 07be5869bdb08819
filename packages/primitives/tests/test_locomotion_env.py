"""The locomotion environment: Gymnasium registration and check_env, the observation layout, the
vectorised form's auto-reset, terminations, and clear errors for bad input."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gaitstack.errors import GaitstackError, RegistryError
from gaitstack_primitives import ENV_ID
from gaitstack_primitives.env_params import LocomotionEnvParams
from gaitstack_primitives.locomotion_batch import LocomotionBatch
from gaitstack_primitives.locomotion_env import LocomotionEnv
from gymnasium.utils.env_checker import check_env


@pytest.mark.filterwarnings("ignore:.*observation space (minimum|maximum) value is:UserWarning")
@pytest.mark.parametrize("machine", [None, "trot"])
def test_registered_env_passes_check_env(machine):
    env = gym.make(ENV_ID, robot="aliengo", reward_machine=machine)
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=1)
    n = 12
    expected = 4 * n + 1 + 3 + 3 + 3 + 3 + (3 if machine else 0)  # trot machine: 2 states + dwell
    assert obs.shape == (expected,) and env.action_space.shape == (n,)
    _, reward, terminated, truncated, info = env.step(np.zeros(n, np.float32))
    assert np.isfinite(reward) and not terminated and not truncated
    assert "reward/lin_vel_xy_tracking" in info and info["foot_contact"].all()
    env.close()


def test_standing_still_tracks_the_zero_command_and_observation_blocks():
    env = LocomotionEnv(robot="aliengo")
    obs, _ = env.reset(seed=0)
    spec = env.batch.obs_spec
    blocks, start = {}, 0
    for name, size in spec.blocks.items():
        blocks[name] = obs[start : start + size]
        start += size
    assert blocks["gravity"] == pytest.approx([0, 0, -1], abs=1e-6)
    assert blocks["base_height"][0] == pytest.approx(env.batch.robot.nominal_base_height, abs=0.01)
    assert np.allclose(blocks["command"], 0.0)
    total = 0.0
    for _ in range(50):  # 1 s holding the default pose under the first (standing) command
        _, r, term, _, info = env.step(np.zeros(12, np.float32))
        assert not term
        total += r
    assert info["reward/lin_vel_xy_tracking"] == pytest.approx(10.0, abs=0.05)
    assert total / 50 > 9.0


def test_vec_env_resets_finished_environments_with_terminal_observation():
    pytest.importorskip("stable_baselines3")
    from gaitstack_primitives.sb3_vec_env import LocomotionVecEnv

    params = LocomotionEnvParams(robot="aliengo", episode_s=0.2)  # 10 steps
    venv = LocomotionVecEnv(params, 3, seed=0)
    obs = venv.reset()
    assert obs.shape == (3, venv.observation_space.shape[0])
    for k in range(10):
        obs, reward, done, infos = venv.step(np.zeros((3, 12)))
    assert done.all() and all(i["TimeLimit.truncated"] for i in infos)
    assert all("terminal_observation" in i and i["episode"]["l"] == 10 for i in infos)
    assert venv.batch.steps.max() == 0  # reset at once


def test_forbidden_contact_terminates_with_the_terminal_penalty():
    batch = LocomotionBatch(LocomotionEnvParams(robot="aliengo", terminate_on_fall=False), 1)
    batch.reset()
    d = batch.datas[0]
    d.qpos[batch.ix.base_qpos + 2] = 0.12  # drop the body onto the ground
    import mujoco

    mujoco.mj_forward(batch.model, d)
    terminated = False
    for _ in range(20):
        _, reward, term, _, info = batch.step(np.zeros((1, 12)))
        if term[0]:
            terminated = True
            break
    assert terminated and info["terms"]["terminal"][0] == -200.0


def test_bad_input_is_clear():
    with pytest.raises(RegistryError, match="unknown reward term 'lin_vel_tracking'") as err:
        LocomotionEnv(robot="aliengo", rewards={"lin_vel_tracking": 1.0})
    assert "lin_vel_xy_tracking" in str(err.value)
    with pytest.raises(GaitstackError, match="unknown robot"):
        LocomotionEnv(robot="alienggo")
    with pytest.raises(GaitstackError, match="env.action_scale"):
        LocomotionEnv(robot="aliengo", action_scale=-1)
    with pytest.raises(GaitstackError, match="feet"):
        LocomotionEnv(robot="quadruped-ctrnn", reward_machine="trot")


def test_machine_gate_scales_the_machine_reward_by_the_tracking_error():
    params = dict(robot="aliengo", reward_machine="trot", commands={"mode": "fixed", "fixed": (1.0, 0.0, 0.0)})
    gated = LocomotionBatch(LocomotionEnvParams(**params, machine_gate=0.5), 1)
    plain = LocomotionBatch(LocomotionEnvParams(**params), 1)
    for batch in (gated, plain):
        batch.reset()
        batch.vrm.step = lambda contacts: (np.array([400.0]), np.array([True]))  # a paid transition every step
    _, _, _, _, info_g = gated.step(np.zeros((1, 12)))
    _, _, _, _, info_p = plain.step(np.zeros((1, 12)))
    v = info_g["base_lin_vel"][0, :2]
    expected = 400.0 * np.exp(-np.sum((np.array([1.0, 0.0]) - v) ** 2) / 0.25)
    assert info_g["terms"]["reward_machine"][0] == pytest.approx(expected)
    assert info_g["terms"]["reward_machine"][0] < 10.0  # standing at a 1 m/s command: almost nothing
    assert info_p["terms"]["reward_machine"][0] == 400.0
