"""The QP against an independent solve of the same problem, and against its constraints."""

from __future__ import annotations

import numpy as np
import pytest
from gaitstack_mpc.mpc_problem import MPCInstance, MPCWeights
from gaitstack_mpc.qp_solvers import CondensedMPCSolver, SparseMPCSolver
from gaitstack_mpc.srb_dynamics import GRAVITY, discrete_a, discrete_b
from scipy.optimize import minimize

MASS = 12.45
INERTIA = np.diag([0.15, 0.40, 0.42])
WEIGHTS = MPCWeights(np.array([10, 10, 5, 60, 60, 100, 0, 0, 0.5, 50, 100, 1, 0.0]), 4e-6, 0.6, 0.0, 180.0)
FEET = np.array([[0.18, -0.13, 0.0], [0.18, 0.13, 0.0], [-0.18, -0.13, 0.0], [-0.18, 0.13, 0.0]])


def random_instance(rng: np.random.Generator, horizon: int) -> MPCInstance:
    dt = 0.025
    x0 = np.zeros(13)
    x0[0:3] = rng.normal(0, [0.05, 0.05, 0.3])
    x0[3:6] = [rng.normal(0, 0.02), rng.normal(0, 0.02), 0.28 + rng.normal(0, 0.01)]
    x0[6:9] = rng.normal(0, 0.2, 3)
    x0[9:12] = rng.normal(0, 0.2, 3)
    x0[12] = GRAVITY
    v = np.array([rng.uniform(-0.5, 1.0), rng.uniform(-0.3, 0.3), 0.0])
    yaw_rate = rng.uniform(-0.5, 0.5)
    yaw = x0[2] + yaw_rate * dt * np.arange(horizon)
    x_ref = np.zeros((horizon, 13))
    for k in range(horizon):
        x_ref[k] = [
            0,
            0,
            yaw[k] + yaw_rate * dt,
            *(x0[3:5] + v[:2] * dt * (k + 1)),
            0.3,
            0,
            0,
            yaw_rate,
            *v[:2],
            0,
            GRAVITY,
        ]
    phase = rng.integers(0, 20)
    contact = np.zeros((horizon, 4), dtype=bool)
    for k in range(horizon):
        first_pair = ((phase + k) // 8) % 2 == 0
        contact[k] = [first_pair, not first_pair, not first_pair, first_pair]
        if (phase + k) % 8 in (0, 1):
            contact[k] = True  # double support
    r = np.repeat((FEET + rng.normal(0, 0.02, FEET.shape))[None], horizon, axis=0) - x_ref[:, None, 3:6]
    r[..., 2] = -0.28
    return MPCInstance(x0, x_ref, r, contact, yaw, dt, MASS, INERTIA)


def independent_solve(inst: MPCInstance, w: MPCWeights) -> np.ndarray:
    """SLSQP on the condensed problem, built here from discrete_a / discrete_b directly."""
    H, m = inst.horizon, 3 * inst.n_feet
    a = [discrete_a(inst.yaw[k], inst.dt) for k in range(H)]
    b = [discrete_b(inst.yaw[k], inst.r[k], inst.mass, inst.inertia, inst.dt) for k in range(H)]
    sx, su = [], []
    xs, us = np.eye(13), np.zeros((13, H * m))
    for k in range(H):
        xs = a[k] @ xs
        us = a[k] @ us
        us[:, k * m : (k + 1) * m] += b[k]
        sx.append(xs.copy())
        su.append(us.copy())
    sx, su = np.vstack(sx), np.vstack(su)
    qbar = np.tile(w.q, H)
    hess = 2 * (su.T @ (qbar[:, None] * su) + w.r * np.eye(H * m))
    grad = 2 * su.T @ (qbar * (sx @ inst.x0 - inst.x_ref.ravel()))
    rows, lo, hi = [], [], []
    for k in range(H):
        for i in range(inst.n_feet):
            c = k * m + 3 * i
            for axis in (0, 1):
                for sign in (1.0, -1.0):
                    row = np.zeros(H * m)
                    row[c + axis], row[c + 2] = sign, -w.mu
                    rows.append(-row)  # SLSQP wants g(x) >= 0
            ez = np.zeros(H * m)
            ez[c + 2] = 1.0
            rows += [ez, -ez]
            on = float(inst.contact[k, i])
            lo += [0, 0, 0, 0, -on * w.f_min]
            hi.append(on * w.f_max)
    # constraint vector g(U) = G U + h >= 0
    g_rows, h = [], []
    j = 0
    for k in range(H):
        for i in range(inst.n_feet):
            on = float(inst.contact[k, i])
            g_rows += rows[j : j + 4]
            h += [0.0] * 4
            g_rows.append(rows[j + 4])
            h.append(-on * w.f_min)
            g_rows.append(rows[j + 5])
            h.append(on * w.f_max)
            j += 6
    g_mat, h = np.array(g_rows), np.array(h)
    u0 = np.zeros(H * m)
    res = minimize(
        lambda u: 0.5 * u @ hess @ u + grad @ u,
        u0,
        jac=lambda u: hess @ u + grad,
        method="SLSQP",
        constraints=[{"type": "ineq", "fun": lambda u: g_mat @ u + h, "jac": lambda u: g_mat}],
        options={"maxiter": 500, "ftol": 1e-12},
    )
    assert res.success, res.message
    return res.x.reshape(H, m)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("solver_type", [SparseMPCSolver, CondensedMPCSolver])
def test_forces_match_an_independent_solve(seed, solver_type):
    rng = np.random.default_rng(seed)
    inst = random_instance(rng, horizon=6)
    result = solver_type(6, 4, WEIGHTS, eps=1e-7).solve(inst)
    assert result.ok, result.status
    reference = independent_solve(inst, WEIGHTS)
    mg = MASS * -GRAVITY
    # at the controller's default tolerance the cost is within 1 % of the optimum
    loose = solver_type(6, 4, WEIGHTS).solve(inst)
    assert inst.cost(loose.u, WEIGHTS) <= inst.cost(reference, WEIGHTS) * 1.01 + 1e-9
    assert np.abs(result.u - reference).max() < 0.01 * mg  # within 1 % of m g, every force of every step
    assert inst.constraint_violation(result.u, WEIGHTS) < 1e-3 * mg
    assert np.all(result.u.reshape(6, 4, 3)[~inst.contact] == pytest.approx(0.0, abs=1e-3 * mg))  # swing feet: no force


def test_sparse_and_condensed_agree_over_a_sequence():
    rng = np.random.default_rng(7)
    sparse, condensed = SparseMPCSolver(10, 4, WEIGHTS, eps=1e-7), CondensedMPCSolver(10, 4, WEIGHTS, eps=1e-7)
    for _ in range(10):  # warm-started updates of one problem object each
        inst = random_instance(rng, horizon=10)
        a, b = sparse.solve(inst), condensed.solve(inst)
        assert a.ok and b.ok
        assert np.abs(a.u[0] - b.u[0]).max() < 0.01 * MASS * 9.81


def test_standing_still_shares_the_weight():
    H = 10
    x0 = np.zeros(13)
    x0[5], x0[12] = 0.3, GRAVITY
    x_ref = np.tile(x0, (H, 1))
    r = np.repeat((FEET - [0, 0, 0.3])[None], H, axis=0)
    inst = MPCInstance(x0, x_ref, r, np.ones((H, 4), dtype=bool), np.zeros(H), 0.025, MASS, INERTIA)
    u = SparseMPCSolver(H, 4, WEIGHTS, eps=1e-7).solve(inst).u.reshape(H, 4, 3)
    # the applied (first) step carries the weight; only the last steps of the horizon sag
    assert u[0, :, 2].sum() == pytest.approx(MASS * 9.81, rel=0.01)
    assert u[0, :, 2] == pytest.approx([u[0, :, 2].mean()] * 4, rel=0.05)  # shared equally by symmetric feet
    assert np.abs(u[..., :2]).max() < 1.0


@pytest.mark.parametrize("solver_type", [SparseMPCSolver, CondensedMPCSolver])
def test_a_failed_setup_is_reported_as_itself_every_time(solver_type, monkeypatch):
    """An OSQP setup failure must not leave a half-made problem behind (every later solve then died
    of AttributeError, hiding the cause): each solve retries the setup and raises its real error,
    and once setup works, solving works."""
    import osqp

    real = osqp.OSQP.setup
    calls = {"n": 0}

    def failing(self, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] <= 2:
            raise ValueError("P is not positive semidefinite (injected)")
        return real(self, *args, **kwargs)

    monkeypatch.setattr(osqp.OSQP, "setup", failing)
    solver = solver_type(6, 4, WEIGHTS)
    inst = random_instance(np.random.default_rng(0), horizon=6)
    for _ in range(2):
        with pytest.raises(ValueError, match="injected"):
            solver.solve(inst)
    assert solver.solve(inst).ok


def test_mpc_params_cross_field_rules_and_bounds_fail_at_validation():
    from gaitstack import ManifestError, loads_manifest

    base = """
name = "t"
[robot]
name = "a1"
[controller]
name = "convex-mpc"
params = {{ {params} }}
[task]
name = "stand"
params = {{ duration = 1.0 }}
"""
    with pytest.raises(ManifestError, match=r"controller\.params: f_min \(200.0 N\) must not exceed f_max"):
        loads_manifest(base.format(params="f_min = 200.0, f_max = 100.0"))
    with pytest.raises(ManifestError, match=r"controller\.params\.mu: Input should be less than or equal to 3"):
        loads_manifest(base.format(params="mu = 1e12"))
    with pytest.raises(ManifestError, match=r"controller\.params\.mu: Input should be a finite number"):
        loads_manifest(base.format(params="mu = inf"))


@pytest.mark.parametrize("horizon", [1, 4, 10])
def test_sparse_update_writes_the_blocks_values(horizon):
    """The index-mapped update of the constraint values equals the QP assembled from the blocks
    A_k, B_k of discrete_a / discrete_b (each step's own yaw, footholds), entry by entry, also after
    the instance changes (the maps write only what changes)."""
    import scipy.sparse as sp

    rng = np.random.default_rng(3)
    solver = SparseMPCSolver(horizon, 4, WEIGHTS)
    for _ in range(3):
        inst = random_instance(rng, horizon)
        ax = solver._update_values(inst).copy()
        got = sp.csc_matrix((ax, solver._A.indices, solver._A.indptr), shape=solver._A.shape).toarray()
        want = np.zeros_like(got)
        nx = 13 * horizon
        for k in range(horizon):
            rows = slice(13 * k, 13 * k + 13)
            want[rows, 13 * k : 13 * k + 13] = np.eye(13)
            if k > 0:
                want[rows, 13 * (k - 1) : 13 * k] = -discrete_a(inst.yaw[k], inst.dt)
            want[rows, nx + 12 * k : nx + 12 * k + 12] = -discrete_b(
                inst.yaw[k], inst.r[k], inst.mass, inst.inertia, inst.dt
            )
        dyn = slice(0, nx)
        assert np.allclose(got[dyn], want[dyn], atol=1e-12), np.abs(got[dyn] - want[dyn]).max()
        assert np.array_equal(got[nx:] != 0, solver._A.toarray()[nx:] != 0)  # the force rows untouched
