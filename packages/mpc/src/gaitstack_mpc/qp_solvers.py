"""The MPC problem as an OSQP QP, in the sparse and the condensed formulation.

Both build the QP once with a fixed sparsity pattern and then, every tick, only update values
(``Ax`` / ``Px`` in the order of the matrices' CSC data), vectors and bounds, warm-starting from the
previous solution.

Sparse: variables ``z = [x_1 .. x_H, u_0 .. u_{H-1}]`` (13 H + 3 n H); the dynamics are equality rows
``x_1 - B_0 u_0 = A_0 x0`` and ``x_{k+1} - A_k x_k - B_k u_k = 0``; P is constant (block-diagonal Q, R),
only ``q``, the A values of A_k / B_k and the bounds change.

Condensed: variables ``U`` only; ``X = S_x x0 + S_u U``; ``P = 2 (S_u^T Qbar S_u + R I)`` is dense and
changes every tick, the constraint matrix (friction pyramid, normal-force bounds) is constant.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp

from gaitstack_mpc.mpc_problem import MPCInstance, MPCWeights
from gaitstack_mpc.srb_dynamics import N_STATE, discrete_a, skew_rows, yaw_rotations

OSQP_SETTINGS = dict(verbose=False, warm_starting=True, polishing=False, max_iter=4000, adaptive_rho=True)
"""OSQP checks convergence every 25 iterations (its default): warm-started, the a1 trot converges in
26-30, so it runs 50. Checking every 10 stops at 30 (0.30 against 0.46 ms of OSQP per solve,
tools/bench/bench_mpc.py), but the less converged forces walk measurably differently: the AMCL
navigation test's tracking error rose on 4 of 4 seeds (median 0.087 -> 0.104 m), so the default stays."""
DEFAULT_EPS = 1e-4
"""OSQP's absolute and relative tolerance. With R = 4e-6 the force distribution among stance feet is
only weakly determined by the cost, so at 1e-4 forces may differ from the exact optimum by a few
newtons while the cost is within 1e-3 of it; 1e-7 pins them down (see tests/test_qp.py)."""
OK_STATUS = {"solved", "solved inaccurate"}


@dataclass
class SolveResult:
    u: np.ndarray  # (H, 3 n_feet) [N]
    status: str
    ok: bool
    iterations: int
    solve_time_s: float  # OSQP's own
    total_time_s: float  # including the Python update


def _result(res, forces_start: int, horizon: int, n_feet: int, start: float) -> SolveResult:
    """The forces (H, 3 n) of an OSQP result whose variables hold them from ``forces_start`` on."""
    status = str(res.info.status)
    ok = status in OK_STATUS and res.x is not None and bool(np.all(np.isfinite(res.x)))
    shape = (horizon, 3 * n_feet)
    u = res.x[forces_start:].reshape(shape) if ok else np.zeros(shape)
    return SolveResult(u, status, ok, int(res.info.iter), float(res.info.solve_time), time.perf_counter() - start)


def _force_rows(n_feet: int, horizon: int, mu: float, col0: int) -> tuple[list, list, list]:
    """Triplets of the normal-force row and the 4 friction-pyramid rows of each foot at each step,
    ``+-f_x - mu f_z <= 0``, ``+-f_y - mu f_z <= 0``; forces start at column ``col0``, (k, foot, xyz)."""
    rows: list[int] = []
    cols: list[int] = []
    vals: list[float] = []
    pyramid = ((0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0))
    for block in range(horizon * n_feet):
        row, c = 5 * block, col0 + 3 * block
        rows.append(row)
        cols.append(c + 2)
        vals.append(1.0)
        for j, (axis, sign) in enumerate(pyramid):
            rows += [row + 1 + j, row + 1 + j]
            cols += [c + axis, c + 2]
            vals += [sign, -mu]
    return rows, cols, vals


def _force_bounds(contact: np.ndarray, w: MPCWeights) -> tuple[np.ndarray, np.ndarray]:
    c = contact.astype(float).ravel()  # (H n,)
    lo = np.zeros((len(c), 5))
    hi = np.zeros((len(c), 5))
    lo[:, 0], hi[:, 0] = c * w.f_min, c * w.f_max
    lo[:, 1:] = -np.inf
    return lo.ravel(), hi.ravel()


class SparseMPCSolver:
    name = "sparse"

    def __init__(self, horizon: int, n_feet: int, weights: MPCWeights, eps: float = DEFAULT_EPS) -> None:
        self.horizon, self.n_feet, self.w = horizon, n_feet, weights
        self.settings = {**OSQP_SETTINGS, "eps_abs": eps, "eps_rel": eps}
        H, n = horizon, n_feet
        self.nx, self.nu = N_STATE * H, 3 * n * H
        nz = self.nx + self.nu
        qdiag = np.tile(weights.q, H)
        self._P = sp.diags(np.concatenate([2 * qdiag, 2 * weights.r * np.ones(self.nu)])).tocsc()
        self._qdiag = qdiag
        # dynamics rows: pattern positions of A_d (diag, R block, p-v, vz-g) and of B_d
        a_mask = np.eye(N_STATE, dtype=bool)
        a_mask[0:3, 6:9] = True
        a_mask[3:6, 9:12] |= np.eye(3, dtype=bool)
        a_mask[11, 12] = True
        b_mask = np.zeros((N_STATE, 3 * n), dtype=bool)
        b_mask[6:9, :] = True
        for i in range(n):
            b_mask[9:12, 3 * i : 3 * i + 3] |= np.eye(3, dtype=bool)
        self._a_mask, self._b_mask = a_mask, b_mask
        ar, ac = np.nonzero(a_mask)
        br, bc = np.nonzero(b_mask)
        rows: list = []
        cols: list = []
        for k in range(H):  # +I on x_{k+1}
            rows += list(N_STATE * k + np.arange(N_STATE))
            cols += list(N_STATE * k + np.arange(N_STATE))
        self._a_start = len(rows)  # then -A_k on x_k (k = 1 .. H-1), step-major, mask order
        for k in range(1, H):
            rows += list(N_STATE * k + ar)
            cols += list(N_STATE * (k - 1) + ac)
        self._b_start = len(rows)  # then -B_k on u_k (k = 0 .. H-1)
        for k in range(H):
            rows += list(N_STATE * k + br)
            cols += list(self.nx + 3 * n * k + bc)
        self._b_end = len(rows)
        fr, fc, fv = _force_rows(n, H, weights.mu, self.nx)
        rows += [N_STATE * H + r for r in fr]
        cols += fc
        self._n_rows = N_STATE * H + 5 * n * H
        values = np.zeros(len(rows))
        values[: self._b_end] = 1.0
        values[self._b_end :] = fv
        self._values = values
        # CSC data order: build with slot ids as data, read back the permutation
        ids = sp.coo_matrix((np.arange(1, len(rows) + 1, dtype=float), (rows, cols)), shape=(self._n_rows, nz)).tocsc()
        self._perm = ids.data.astype(int) - 1
        self._A = sp.csc_matrix((values[self._perm], ids.indices, ids.indptr), shape=ids.shape)
        self._prob: osqp.OSQP | None = None
        self._index_maps(a_mask, b_mask)

    def _index_maps(self, a_mask: np.ndarray, b_mask: np.ndarray) -> None:
        """Where the entries that change with the instance lie in the CSC data array OSQP holds
        (``Ax``): ``-R_z(yaw_k)^T dt`` of A_k (k = 1..H-1) at rows 0:3, columns 6:9, and
        ``-I_w,k^-1 [r_ik]_x dt`` of B_k at rows 6:9 (k = 0..H-1); and the constant ones
        (the identity of -A_k; ``-dt`` of p-v and v_z-g in A_k, ``-dt / m`` of B_k's rows 9:12, which
        follow dt and m).
        A tick then writes two vectorised blocks into ``Ax`` instead of rebuilding A_k and B_k."""
        H, n = self.horizon, self.n_feet
        csc_of_slot = np.empty_like(self._perm)
        csc_of_slot[self._perm] = np.arange(len(self._perm))  # Ax[csc_of_slot[s]] is slot s
        # slot of mask entry (row, col) of step k: start + k * count + its rank in the mask's row-major order
        a_rank = np.full(a_mask.shape, -1)
        a_rank[a_mask] = np.arange(a_mask.sum())
        b_rank = np.full(b_mask.shape, -1)
        b_rank[b_mask] = np.arange(b_mask.sum())
        a_steps = self._a_start + a_mask.sum() * np.arange(H - 1)[:, None, None]  # (H-1, 1, 1), steps 1..H-1
        b_steps = self._b_start + b_mask.sum() * np.arange(H)[:, None, None]  # (H, 1, 1)
        self._yaw_pos = csc_of_slot[a_steps + a_rank[0:3, 6:9]]  # (H-1, 3, 3)
        self._ang_pos = csc_of_slot[b_steps + b_rank[6:9, :]]  # (H, 3, 3 n)
        dt_entries = np.concatenate([a_rank[3:6, 9:12][np.eye(3, dtype=bool)], [a_rank[11, 12]]])
        self._a_dt_pos = csc_of_slot[(a_steps[:, :, 0] + dt_entries).ravel()]
        mass_entries = np.concatenate([b_rank[9:12, 3 * i : 3 * i + 3][np.eye(3, dtype=bool)] for i in range(n)])
        self._b_mass_pos = csc_of_slot[(b_steps[:, :, 0] + mass_entries).ravel()]
        self._ax = self._A.data.copy()  # the current Ax, updated in place
        diagonal = a_rank[np.eye(N_STATE, dtype=bool)]
        self._ax[csc_of_slot[(a_steps[:, :, 0] + diagonal).ravel()]] = -1.0  # -A_k's identity part
        self._constants: tuple[float, float] | None = None  # (dt, mass) the constant entries hold
        self._inverse: tuple[np.ndarray, np.ndarray] | None = None  # (body inertia, its inverse)

    def _update_values(self, inst: MPCInstance) -> np.ndarray:
        """``Ax`` for ``inst``: the same values as the blocks of :func:`discrete_blocks` would give
        (``-A_k``, ``-B_k`` at the dynamics rows; ``tests/test_qp.py`` compares them), computed only
        where they change (:meth:`_index_maps`)."""
        ax, dt = self._ax, inst.dt
        if self._constants != (dt, inst.mass):
            ax[self._a_dt_pos] = -dt
            ax[self._b_mass_pos] = -dt / inst.mass
            self._constants = (dt, inst.mass)
        rz = yaw_rotations(inst.yaw)  # (H, 3, 3)
        rz_t = np.transpose(rz, (0, 2, 1))
        ax[self._yaw_pos] = rz_t[1:] * -dt
        inv_iw = rz @ self._inertia_inv(inst.inertia) @ rz_t  # (H, 3, 3) world inverse inertia
        ax[self._ang_pos] = (inv_iw @ skew_rows(inst.r)) * -dt  # (H, 3, 3 n)
        return ax

    def _inertia_inv(self, inertia: np.ndarray) -> np.ndarray:
        """I^-1 of the body inertia (3, 3), inverted again only when the instance's inertia changes."""
        if self._inverse is None or not np.array_equal(self._inverse[0], inertia):
            self._inverse = (inertia.copy(), np.linalg.inv(inertia))
        return self._inverse[1]

    def solve(self, inst: MPCInstance) -> SolveResult:
        start = time.perf_counter()
        ax = self._update_values(inst)
        q = np.concatenate([-2 * self._qdiag * inst.x_ref.ravel(), np.zeros(self.nu)])
        lo_f, hi_f = _force_bounds(inst.contact, self.w)
        dyn = np.zeros(self.nx)
        dyn[:N_STATE] = discrete_a(inst.yaw[0], inst.dt) @ inst.x0  # A_0 alone (inst.blocks would build all H)
        lo, hi = np.concatenate([dyn, lo_f]), np.concatenate([dyn, hi_f])
        if self._prob is None:
            self._A.data[:] = ax
            prob = osqp.OSQP()  # kept only once set up: a failed setup is retried (and reported) every solve
            prob.setup(self._P, q, self._A, lo, hi, **self.settings)
            self._prob = prob
        else:
            self._prob.update(q=q, l=lo, u=hi, Ax=ax)
        return _result(self._prob.solve(raise_error=False), self.nx, self.horizon, self.n_feet, start)


class CondensedMPCSolver:
    name = "condensed"

    def __init__(self, horizon: int, n_feet: int, weights: MPCWeights, eps: float = DEFAULT_EPS) -> None:
        self.horizon, self.n_feet, self.w = horizon, n_feet, weights
        self.settings = {**OSQP_SETTINGS, "eps_abs": eps, "eps_rel": eps}
        self.nu = 3 * n_feet * horizon
        fr, fc, fv = _force_rows(n_feet, horizon, weights.mu, 0)
        self._A = sp.csc_matrix((fv, (fr, fc)), shape=(5 * n_feet * horizon, self.nu))
        iu = np.triu_indices(self.nu)
        order = np.lexsort((iu[0], iu[1]))  # CSC order of the upper triangle: by column, then row
        self._tri_rows, self._tri_cols = iu[0][order], iu[1][order]
        self._P = sp.csc_matrix((np.ones(len(order)), (self._tri_rows, self._tri_cols)), shape=(self.nu, self.nu))
        self._qbar = np.tile(weights.q, horizon)
        self._prob: osqp.OSQP | None = None

    def _condense(self, inst: MPCInstance) -> tuple[np.ndarray, np.ndarray]:
        H, m = self.horizon, 3 * self.n_feet
        sx = np.zeros((H * N_STATE, N_STATE))
        su = np.zeros((H * N_STATE, H * m))
        x_part = np.eye(N_STATE)
        u_part = np.zeros((N_STATE, H * m))
        a_all, b_all = inst.blocks
        for k in range(H):
            a = a_all[k]
            x_part = a @ x_part
            u_part[:, : k * m] = a @ u_part[:, : k * m]
            u_part[:, k * m : (k + 1) * m] = b_all[k]
            sx[k * N_STATE : (k + 1) * N_STATE] = x_part
            su[k * N_STATE : (k + 1) * N_STATE] = u_part
        hess = 2 * (su.T @ (self._qbar[:, None] * su) + self.w.r * np.eye(H * m))
        grad = 2 * su.T @ (self._qbar * (sx @ inst.x0 - inst.x_ref.ravel()))
        return hess, grad

    def solve(self, inst: MPCInstance) -> SolveResult:
        start = time.perf_counter()
        hess, grad = self._condense(inst)
        px = hess[self._tri_rows, self._tri_cols]
        lo, hi = _force_bounds(inst.contact, self.w)
        if self._prob is None:
            self._P.data[:] = px
            prob = osqp.OSQP()  # kept only once set up: a failed setup is retried (and reported) every solve
            prob.setup(self._P, grad, self._A, lo, hi, **self.settings)
            self._prob = prob
        else:
            self._prob.update(Px=px, q=grad, l=lo, u=hi)
        return _result(self._prob.solve(raise_error=False), 0, self.horizon, self.n_feet, start)


SOLVERS = {"sparse": SparseMPCSolver, "condensed": CondensedMPCSolver}
