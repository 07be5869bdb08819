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
    for _ in range(10):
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


def test_machine_yaw_gate_pays_the_pattern_only_while_the_robot_turns_as_asked():
    """A 1 rad/s yaw-rate command to a robot that stands: the yaw gate scales the bonus by exp(-(1 - omega)^2 /
    0.5^2), ~2 % of it; the linear gate alone would pay it whole (nothing to track in x and y)."""
    params = dict(robot="aliengo", reward_machine="trot", commands={"mode": "fixed", "fixed": (0.0, 0.0, 1.0)})
    gated = LocomotionBatch(LocomotionEnvParams(**params, machine_gate=0.5, machine_gate_yaw=0.5), 1)
    linear = LocomotionBatch(LocomotionEnvParams(**params, machine_gate=0.5), 1)
    for batch in (gated, linear):
        batch.reset()
        batch.vrm.step = lambda contacts: (np.array([400.0]), np.array([True]))
    _, _, _, _, info_g = gated.step(np.zeros((1, 12)))
    _, _, _, _, info_l = linear.step(np.zeros((1, 12)))
    v, omega = info_g["base_lin_vel"][0, :2], gated.qvel[0, gated.ix.base_dof + 5]
    expected = 400.0 * np.exp(-np.sum(v**2) / 0.25) * np.exp(-((1.0 - omega) ** 2) / 0.25)
    assert info_g["terms"]["reward_machine"][0] == pytest.approx(expected)
    assert info_g["terms"]["reward_machine"][0] < 10.0
    assert info_l["terms"]["reward_machine"][0] > 300.0


def test_observed_command_adds_the_wrapped_clipped_heading_correction():
    from gaitstack_primitives.observation import observed_command

    command = np.array([[1.0, 0.1, 0.2], [0.0, 0.0, 0.0], [0.0, 0.0, -0.5]])
    yaw_error = np.array([0.1, 3.5, -2.0])  # 3.5 rad wraps to 3.5 - 2 pi = -2.78 rad
    out = observed_command(command, yaw_error, gain=2.0, limit=1.0)
    assert out[:, :2] == pytest.approx(command[:, :2])
    assert out[:, 2] == pytest.approx([0.2 + 0.2, -1.0, -0.5 - 1.0])
    assert observed_command(command, yaw_error, gain=0.0, limit=1.0) is command  # off: unchanged


def test_heading_hold_makes_the_heading_error_observable():
    fixed = {"mode": "fixed", "fixed": (0.0, 0.0, 0.0)}
    held = LocomotionBatch(LocomotionEnvParams(robot="aliengo", heading_gain=2.0, commands=fixed), 2)
    plain = LocomotionBatch(LocomotionEnvParams(robot="aliengo", commands=fixed), 2)
    start = held.obs_spec.size - 3  # the command block ends the observation without machine or clip
    assert list(held.obs_spec.blocks)[-1] == "command"
    stepped = []
    for batch in (held, plain):
        obs = batch.reset()
        assert obs[:, start + 2] == pytest.approx(0.0)  # commanded heading = the robot's heading at reset
        batch.heading += np.array([0.2, -3.0])  # command a heading 0.2 rad left / 3 rad right
        stepped.append(batch.step(np.zeros((2, 12)))[0])
    obs, obs_plain = stepped
    rot = held.qpos[:, held.ix.base_qpos + 3 : held.ix.base_qpos + 7]
    yaw = np.arctan2(2 * (rot[:, 0] * rot[:, 3] + rot[:, 1] * rot[:, 2]), 1 - 2 * (rot[:, 2] ** 2 + rot[:, 3] ** 2))
    expected = np.clip(2.0 * (np.array([0.2, -3.0]) - yaw), -1.0, 1.0) * 0.25  # observation scale of yaw rate
    assert obs[:, start + 2] == pytest.approx(expected, abs=1e-5)
    assert expected == pytest.approx([0.1, -0.25], abs=0.01)
    assert obs_plain[:, start + 2] == pytest.approx(0.0)  # without heading hold the error is invisible
