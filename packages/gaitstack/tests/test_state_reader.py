"""The state reader's rows: what a RobotState holds against MjData, how long it stays valid, and the
recording made from the rows against the states it was made of."""

from __future__ import annotations

import mujoco
import numpy as np
from gaitstack.robot import RobotDescription
from gaitstack.sim.recorder import Recorder
from gaitstack.sim.state_reader import StateReader
from gaitstack.types import JointCommand, VelocityCommand
from gaitstack.world.builder import build_world
from gaitstack.world.flat import FlatGround, FlatParams


def world_and_data(testbot_folder):
    robot = RobotDescription.from_folder(testbot_folder)
    world = build_world(robot, [("flat", FlatGround(FlatParams()))])
    data = world.make_data()
    rng = np.random.default_rng(0)
    data.qvel[:] = rng.normal(0, 0.3, world.model.nv)
    mujoco.mj_step(world.model, data, 5)
    return world, data


def test_a_state_holds_mjdata_values_and_stays_valid_through_the_next_read(testbot_folder):
    world, data = world_and_data(testbot_folder)
    idx = world.indices
    reader = StateReader(world)
    first = reader.read(data)
    want = {
        "t": data.time,
        "base_pos": data.qpos[idx.base_qpos : idx.base_qpos + 3].copy(),
        "base_quat": data.qpos[idx.base_qpos + 3 : idx.base_qpos + 7].copy(),
        "base_lin_vel": data.qvel[idx.base_dof : idx.base_dof + 3].copy(),
        "base_ang_vel": data.qvel[idx.base_dof + 3 : idx.base_dof + 6].copy(),
        "q": data.qpos[idx.joint_qpos].copy(),
        "qd": data.qvel[idx.joint_dof].copy(),
        "tau": data.actuator_force[idx.actuators].copy(),
        "foot_pos": data.site_xpos[idx.foot_sites].copy(),
    }
    for name, value in want.items():
        assert np.array_equal(getattr(first, name), value), name
    assert first.foot_pos.shape == (len(idx.foot_sites), 3)
    mujoco.mj_step(world.model, data, 20)
    second = reader.read(data)
    assert second.t > first.t
    for name, value in want.items():  # the first state is untouched by the second read
        assert np.array_equal(getattr(first, name), value), name
    assert not np.array_equal(second.q, first.q)
    third = reader.read(data)  # the rows alternate: the third read reuses the first state's
    assert third is first and third.t == second.t


def test_the_recording_of_the_rows_equals_the_states(testbot_folder):
    world, data = world_and_data(testbot_folder)
    robot = world.robot
    reader = StateReader(world)
    recorder = Recorder(8, robot.joint_names, robot.foot_names, len(world.terrains), reader.layout)
    n = robot.n_joints
    kept = []
    for k in range(6):
        state = reader.read(data)
        joint = JointCommand(np.full(n, 0.1 * k), np.zeros(n), np.ones(n), np.zeros(n), np.full(n, -k))
        recorder.record(reader.row, state, VelocityCommand(0.1 * k, 0.0, -0.2), joint, {})
        kept.append({f: np.array(getattr(state, f)) for f in ("t", "base_pos", "q", "qd", "tau", "foot_pos")})
        kept[-1]["foot_contact"] = state.foot_contact.copy()
        mujoco.mj_step(world.model, data, 3)
    rec = recorder.finish()
    assert rec.n == 6 and rec.q.shape == (6, n) and rec.foot_pos.shape == (6, len(robot.foot_names), 3)
    for k, state in enumerate(kept):
        for name, value in state.items():
            assert np.array_equal(getattr(rec, name)[k], value), (k, name)
        assert np.allclose(rec.command[k], (0.1 * k, 0.0, -0.2)) and np.allclose(rec.tau_ff[k], -k)
