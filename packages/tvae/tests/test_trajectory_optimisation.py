"""Trot and bound trajectories: the QP's solution satisfies its constraints, the successive QPs converge
to the exact dynamics, and the gaits track their references."""

from __future__ import annotations

import numpy as np
import pytest
from gaitstack_tvae.body_from_robot import robot_description, sagittal_body
from gaitstack_tvae.contact_schedule import contact_schedule
from gaitstack_tvae.dataset_params import TrajectoryDatasetParams
from gaitstack_tvae.sagittal_srb import discrete_blocks
from gaitstack_tvae.trajectory_planner import TrajectorySpec, plan_trajectory, reference_states
from gaitstack_tvae.trajectory_qp import SagittalTrajectoryQP

P = TrajectoryDatasetParams()


@pytest.fixture(scope="module")
def body():
    return sagittal_body(robot_description("a1"))


def _qp(body):
    return SagittalTrajectoryQP(body, P.horizon, P.dt, P.mu, P.u_max, P.r_weights)


@pytest.mark.parametrize(
    ("gait", "speed", "period", "duty"),
    [("trot", 0.8, 0.4, 0.55), ("trot", -0.3, 0.35, 0.5), ("bound", 1.5, 0.3, 0.45)],
)
def test_the_qp_solution_satisfies_its_constraints(body, gait, speed, period, duty):
    spec = TrajectorySpec(gait, speed, 0.28, period, duty, 0.2, np.array([0.0, 0.28, 0.0, speed, 0.0, 0.0]))
    weights = np.asarray(getattr(P, gait).q_weights, float)
    qp = _qp(body)
    times = P.dt * np.arange(P.horizon)
    contact = contact_schedule(gait, period, duty, times, 0.2)
    ref = reference_states(spec, P.horizon, P.dt)
    path = np.vstack([spec.s0, ref])
    footholds = np.tile(body.hip_x, (P.horizon, 1)) + ref[:, :1] - speed * P.dt
    sol = qp.solve(spec.s0, ref, weights, contact, path, footholds)
    assert sol.status == "solved"
    ux, uz = sol.forces[:, 0::2], sol.forces[:, 1::2]
    tol = 1e-4
    assert (uz >= -tol).all() and (uz <= P.u_max + tol).all()
    assert (np.abs(ux) <= P.mu * uz + tol).all()  # friction pyramid
    assert np.abs(sol.forces.reshape(P.horizon, 4, 2)[~contact]).max() < tol  # no force in swing
    a, b, c = discrete_blocks(body, path, footholds, P.dt)
    for k in range(P.horizon):  # the dynamics rows
        assert sol.states[k + 1] == pytest.approx(a @ sol.states[k] + b[k] @ sol.forces[k] + c, abs=1e-4)
    assert abs(sol.states[1:, 3].mean() - speed) < 0.05


def test_successive_qps_converge_to_the_exact_dynamics(body):
    """One QP about the reference leaves a pitch defect of ~0.1 rad at the end of a 1 s trot (the lever
    arms move with the CoM); the successive QPs, linearised about their own path and forces, close it."""
    spec = TrajectorySpec("trot", 0.6, 0.29, 0.42, 0.52, 0.45, np.array([0.0, 0.295, 0.02, 0.65, -0.05, -0.1]))
    weights = np.asarray(P.trot.q_weights, float)
    one = plan_trajectory(_qp(body), spec, weights, iterations=1, tol=1e9)  # one QP, no refinement
    several = plan_trajectory(_qp(body), spec, weights, iterations=6, tol=1e-4)
    assert one.defect > 1e-2
    assert several.defect < 1e-4 and several.successive <= 5


@pytest.mark.parametrize("gait", ["trot", "bound"])
def test_gaits_track_the_commanded_speed_and_stay_up(body, gait):
    r = getattr(P, gait)
    speed = float(np.mean(r.speed)) + 0.3
    spec = TrajectorySpec(
        gait, speed, 0.28, np.mean(r.period), np.mean(r.duty), 0.0, np.array([0, 0.28, 0, speed, 0, 0])
    )
    plan = plan_trajectory(_qp(body), spec, np.asarray(r.q_weights, float), iterations=6, tol=1e-4)
    s = plan.states
    assert abs(s[-1, 0] - speed * P.duration) < 0.05 * speed * P.duration + 0.02
    assert s[:, 1].min() > 0.18 and np.abs(s[:, 2]).max() < 0.4
    assert plan.defect < 5e-3
