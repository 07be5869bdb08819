"""The sagittal body's dynamics: the closed-form rollout against a hand-integrated rigid body, free
fall, the discretisation about a path, and a1's body from its MJCF."""

from __future__ import annotations

import numpy as np
import pytest
from gaitstack import GaitstackError
from gaitstack_tvae.body_from_robot import robot_description, sagittal_body
from gaitstack_tvae.sagittal_srb import GRAVITY, SagittalBody, discrete_blocks, pitch_coupling, rollout

BODY = SagittalBody(12.0, 0.4, np.array([0.19, 0.19, -0.18, -0.18]), ("FR", "FL", "RR", "RL"))


def _hand_integrated(body, s0, u, footholds, dt, substeps=400):
    """Semi-implicit Euler on the rigid body's Newton-Euler equations, written out independently:
    m a = sum f, I alpha = sum (r x f)_y with r = foot - CoM."""
    s = np.array(s0, float)
    out = [s.copy()]
    h = dt / substeps
    for k in range(len(u)):
        f = u[k].reshape(-1, 2) * body.mass * GRAVITY  # [N]
        for _ in range(substeps):
            r = np.stack([footholds[k] - s[0], -s[1] * np.ones(body.n_feet)], axis=1)
            force = f.sum(axis=0) + np.array([0.0, -body.mass * GRAVITY])
            torque = float((r[:, 1] * f[:, 0] - r[:, 0] * f[:, 1]).sum())
            s[3:5] += h * force / body.mass
            s[5] += h * torque / body.inertia_yy
            s[0:3] += h * s[3:6]
        out.append(s.copy())
    return np.array(out)


def test_closed_form_rollout_matches_a_hand_integrated_rigid_body():
    rng = np.random.default_rng(0)
    s0 = np.array([0.1, 0.28, 0.05, 0.7, -0.1, 0.4])
    u = rng.uniform(0.0, 0.5, (10, 8)) * np.tile([0.3, 1.0], 4)  # forward, mostly vertical
    footholds = rng.uniform(-0.3, 0.5, (10, 4))
    exact = rollout(BODY, s0, u, footholds, 0.02)
    coarse = np.abs(exact - _hand_integrated(BODY, s0, u, footholds, 0.02, substeps=200)).max()
    fine = np.abs(exact - _hand_integrated(BODY, s0, u, footholds, 0.02, substeps=1600)).max()
    assert fine < 3e-4 and coarse > 6 * fine  # the first-order integrator converges to the closed form
    batch = rollout(BODY, np.stack([s0, s0]), np.stack([u, u]), np.stack([footholds, footholds]), 0.02)
    assert np.array_equal(batch[1], exact)


def test_free_fall_and_the_unforced_pitch():
    s0 = np.array([0.0, 1.0, 0.1, 0.5, 0.2, -0.3])
    s = rollout(BODY, s0, np.zeros((25, 8)), np.zeros((25, 4)), 0.02)
    t = 0.5
    assert s[-1] == pytest.approx(
        [0.5 * t, 1.0 + 0.2 * t - GRAVITY * t * t / 2, 0.1 - 0.3 * t, 0.5, 0.2 - GRAVITY * t, -0.3]
    )


def test_linear_model_about_a_path_is_exact_on_that_path():
    """When the QP's solution is the path it was linearised about (converged), A s + B u + c (+ the pitch
    coupling at those forces) is the exact step."""
    rng = np.random.default_rng(1)
    s0 = np.array([0.0, 0.28, 0.0, 0.9, 0.0, 0.0])
    u = np.tile([0.05, 0.25], 4) + rng.uniform(-0.02, 0.02, (20, 8))
    footholds = 0.18 * np.array([1, 1, -1, -1]) + 0.9 * 0.02 * np.arange(20)[:, None]
    path = rollout(BODY, s0, u, footholds, 0.02)
    a, b, c = discrete_blocks(BODY, path, footholds, 0.02)
    e, d = pitch_coupling(BODY, path, u, 0.02)
    for k in range(20):
        step = a @ path[k] + b[k] @ u[k] + c
        step[[2, 5]] += e[k] @ path[k][[0, 1, 3, 4]] + d[k]
        assert step == pytest.approx(path[k + 1], abs=1e-12)


def test_a1_body_from_its_mjcf_and_a_robot_with_other_feet_refused():
    body = sagittal_body(robot_description("a1"))
    assert body.mass == pytest.approx(12.45, abs=0.01)
    assert body.feet == ("FR", "FL", "RR", "RL")
    assert body.hip_x[:2] == pytest.approx([0.1886, 0.1886], abs=1e-3) and (body.hip_x[2:] < -0.15).all()
    assert 0.1 < body.inertia_yy < 1.0
    with pytest.raises(GaitstackError, match="robot 'humanoid22' has feet .* written for a quadruped"):
        sagittal_body(robot_description("humanoid22"))
