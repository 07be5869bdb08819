"""Trajectories lifted onto a1: the closed-form legs against MuJoCo, the feet where the plan puts them,
the torques the planned forces ask for, and the planned torques replayed on the robot."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from gaitstack_tvae.body_from_robot import robot_description, sagittal_body
from gaitstack_tvae.dataset_params import TrajectoryDatasetParams
from gaitstack_tvae.leg_kinematics import forward, inverse, jacobian, leg_geometry
from gaitstack_tvae.robot_lift import PROPRIO, lift_trajectory, robot_lift
from gaitstack_tvae.torque_replay import TorqueReplay
from gaitstack_tvae.trajectory_planner import TrajectorySpec, plan_trajectory
from gaitstack_tvae.trajectory_qp import SagittalTrajectoryQP

P = TrajectoryDatasetParams()


@pytest.fixture(scope="module")
def a1():
    return robot_description("a1")


def test_closed_form_legs_match_mujoco(a1):
    g = leg_geometry(a1)
    model = mujoco.MjModel.from_xml_path(str(a1.mjcf_path))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = np.stack([rng.uniform(-0.5, 0.5, 4), rng.uniform(-0.5, 1.5, 4), rng.uniform(-2.5, -1.0, 4)], axis=1)
        data.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
        for i in range(4):
            for j in range(3):
                data.qpos[model.jnt_qposadr[model.joint(a1.joint_names[g.joints[i, j]]).id]] = q[i, j]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        feet = np.array([data.site_xpos[model.site(s).id] - data.qpos[:3] for s in a1.foot_sites])
        assert forward(g, q) == pytest.approx(feet, abs=1e-12)
        assert inverse(g, feet) == pytest.approx(q, abs=1e-9)
        jac = jacobian(g, q)
        for i, site in enumerate(a1.foot_sites):
            full = np.zeros((3, model.nv))
            mujoco.mj_jacSite(model, data, full, None, model.site(site).id)
            cols = [model.jnt_dofadr[model.joint(a1.joint_names[g.joints[i, j]]).id] for j in range(3)]
            assert jac[i] == pytest.approx(full[:, cols], abs=1e-12)


@pytest.fixture(scope="module")
def trot(a1):
    body = sagittal_body(a1)
    spec = TrajectorySpec("trot", 0.7, 0.28, 0.4, 0.55, 0.1, np.array([0.0, 0.28, 0.0, 0.7, 0.0, 0.0]))
    qp = SagittalTrajectoryQP(body, P.horizon, P.dt, P.mu, P.u_max, P.r_weights)
    plan = plan_trajectory(qp, spec, np.asarray(P.trot.q_weights, float))
    lift = robot_lift(a1)
    frames = lift_trajectory(lift, body.hip_x, spec, plan.states, plan.forces, plan.contact, plan.footholds, P.dt, 0.08)
    return body, lift, plan, frames


def test_stance_feet_stand_on_their_footholds_and_swing_feet_clear_the_ground(a1, trot):
    body, lift, plan, frames = trot
    g = lift.geometry
    legs = frames["q"][:, g.joints]  # (H, n, 3)
    pitch = frames["base"][:, 2]
    c, s = np.cos(pitch), np.sin(pitch)
    rot = np.zeros((len(pitch), 3, 3))
    rot[:, 0, 0], rot[:, 0, 2], rot[:, 1, 1], rot[:, 2, 0], rot[:, 2, 2] = c, s, 1.0, -s, c
    base = np.stack([frames["base"][:, 0], np.zeros(len(pitch)), frames["base"][:, 1]], axis=1)
    feet = base[:, None, :] + np.einsum("tij,tnj->tni", rot, forward(g, legs))
    stance = plan.contact
    assert feet[..., 0][stance] == pytest.approx(plan.footholds[stance], abs=1e-9)
    assert feet[..., 2][stance] == pytest.approx(g.foot_radius, abs=1e-9)
    assert feet[..., 2][~stance].max() > g.foot_radius + 0.05  # the swing bump
    assert frames["proprio"].shape == (P.horizon, PROPRIO)
    assert frames["proprio"][:, 18:21] == pytest.approx(np.stack([s, 0 * s, -c], axis=1), abs=1e-6)  # gravity


def test_stance_torques_are_the_planned_forces_through_the_leg(trot):
    """J^T applied back: the stance legs' torques produce exactly the planned ground forces (for a
    non-singular leg, force = J^-T tau)."""
    body, lift, plan, frames = trot
    g = lift.geometry
    legs = frames["q"][:, g.joints]
    pitch = frames["base"][:, 2]
    c, s = np.cos(pitch), np.sin(pitch)
    rot = np.zeros((len(pitch), 3, 3))
    rot[:, 0, 0], rot[:, 0, 2], rot[:, 1, 1], rot[:, 2, 0], rot[:, 2, 2] = c, s, 1.0, -s, c
    jac = np.einsum("tij,tnjk->tnik", rot, jacobian(g, legs))
    tau = frames["tau"][:, g.joints]
    pushed = -np.linalg.solve(np.transpose(jac, (0, 1, 3, 2)), tau[..., None])[..., 0]  # the ground's force
    weight = lift.mass * 9.81
    stance = plan.contact
    assert pushed[..., 0][stance] == pytest.approx(plan.forces[:, 0::2][stance] * weight, abs=1e-3)
    assert pushed[..., 2][stance] == pytest.approx(plan.forces[:, 1::2][stance] * weight, abs=1e-3)


def test_the_planned_trot_replays_on_a1_and_its_torques_help(a1, trot):
    body, lift, plan, frames = trot
    replay = TorqueReplay(a1)
    with_plan = replay.run(frames["q"], frames["qd"], frames["tau"], frames["base"], P.dt)
    pd_only = replay.run(frames["q"], frames["qd"], 0 * frames["tau"], frames["base"], P.dt)
    assert not with_plan.fell
    assert with_plan.height_error < 0.01 and with_plan.height_error < pd_only.height_error
    assert abs(with_plan.vx_mean - with_plan.vx_plan) < 0.2


def test_the_decoders_target_under_the_policys_torque_law_applies_the_planned_torques(trot):
    """tau = tau_dec + kp (q_default - q) - kd qdot with tau_dec = tau_policy gives the planned torques on the plan."""
    body, lift, plan, frames = trot
    applied = frames["tau_policy"] + lift.law_kp * (lift.q_default - frames["q"]) - lift.law_kd * frames["qd"]
    assert applied == pytest.approx(frames["tau"], abs=1e-9)
    assert np.abs(frames["tau_policy"] - frames["tau"]).max() > 10.0  # the posture term is most of it
