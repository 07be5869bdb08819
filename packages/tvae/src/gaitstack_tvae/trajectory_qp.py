"""One trajectory-optimisation QP of the sagittal single rigid body, set up once and updated in place.

Over H steps of ``dt`` (variables z = [s_1 .. s_H (6 H), u_0 .. u_{H-1} (2 n H)])::

    minimise    sum_k (s_k - s_ref,k)^T Q (s_k - s_ref,k) + u_k^T R u_k
    subject to  s_{k+1} = A s_k + B_k u_k + c                  (sagittal_srb.discrete_blocks, s_0 given)
                -mu u_zik <= u_xik <= mu u_zik                 (friction)
                0 <= u_zik <= c_ik u_max                       (c_ik = 1 stance, 0 swing: no force)

Forces are in units of m g (sagittal_srb). The sparsity is the same for every trajectory of a horizon:
only the pitch rows of B_k (lever arms), the right-hand sides (s_0, the contact bounds) and the linear
cost (the reference) change, so OSQP is set up once and each solve writes those into the data it holds
(``update(Ax=..., l=..., u=..., q=...)``), the pitch entries through an index map into its CSC data.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp

from gaitstack_tvae.sagittal_srb import N_STATE, SagittalBody, discrete_blocks, pitch_coupling

# loose tolerances, checked every 10 iterations: the planner refines the few trajectories whose defect
# estimate stays above its tol (1e-4 and 10: 152 trajectories/s; 1e-5 and 25: 122/s; the same defects)
OSQP_SETTINGS = {
    "verbose": False,
    "eps_abs": 1e-4,
    "eps_rel": 1e-4,
    "check_termination": 10,
    "polishing": False,
    "warm_starting": True,
    "max_iter": 4000,
}


@dataclass(frozen=True)
class QPSolution:
    states: np.ndarray  # (H + 1, 6) s_0 .. s_H
    forces: np.ndarray  # (H, 2 n) scaled forces u_0 .. u_{H-1}
    iterations: int
    status: str


class SagittalTrajectoryQP:
    """The QP above for a body, horizon and step; ``solve`` for one reference, contact schedule and
    set of planned lever arms."""

    def __init__(
        self, body: SagittalBody, horizon: int, dt: float, mu: float, u_max: float, r_weights: tuple[float, float]
    ) -> None:
        self.body, self.horizon, self.dt, self.mu, self.u_max = body, horizon, dt, mu, u_max
        n, h = body.n_feet, horizon
        self.ns, self.nu = N_STATE * h, 2 * n * h
        rows, cols, vals = [], [], []
        a, b, _ = discrete_blocks(body, np.zeros((h + 1, N_STATE)), np.ones((h, n)), dt)  # the pattern's values
        for k in range(h):
            r0 = N_STATE * k
            rows += list(range(r0, r0 + N_STATE))  # s_{k+1}
            cols += list(range(r0, r0 + N_STATE))
            vals += [1.0] * N_STATE
            if k > 0:  # -A s_k
                ar, ac = np.nonzero(a)
                rows += list(r0 + ar)
                cols += list(N_STATE * (k - 1) + ac)
                vals += list(-a[ar, ac])
        self._coupling_start = len(rows)
        for k in range(1, h):  # -E_k: the pitch rows on s_k's x, z, xdot, zdot (pitch_coupling; changes)
            for r in (2, 5):
                rows += [N_STATE * k + r] * 4
                cols += list(N_STATE * (k - 1) + np.array([0, 1, 3, 4]))
                vals += [1.0] * 4
        self._pitch_start = len(rows)
        pitch_rows = np.array([2, 5])
        for k in range(h):  # -B_k's pitch rows (every force column): the entries that change
            for r in pitch_rows:
                rows += [N_STATE * k + r] * (2 * n)
                cols += list(self.ns + 2 * n * k + np.arange(2 * n))
                vals += [1.0] * (2 * n)
        for k in range(h):  # -B_k's translation rows (constant)
            br, bc = np.nonzero(b[k][[0, 1, 3, 4]])
            rows += list(N_STATE * k + np.array([0, 1, 3, 4])[br])
            cols += list(self.ns + 2 * n * k + bc)
            vals += list(-b[k][[0, 1, 3, 4]][br, bc])
        row0 = self.ns
        for k in range(h):  # friction: u_x - mu u_z <= 0, -u_x - mu u_z <= 0; then 0 <= u_z <= c u_max
            for i in range(n):
                ux, uz = self.ns + 2 * n * k + 2 * i, self.ns + 2 * n * k + 2 * i + 1
                rows += [row0, row0, row0 + 1, row0 + 1, row0 + 2]
                cols += [ux, uz, ux, uz, uz]
                vals += [1.0, -mu, -1.0, -mu, 1.0]
                row0 += 3
        self.n_rows = row0
        ids = sp.coo_matrix(
            (np.arange(1, len(rows) + 1, dtype=float), (rows, cols)), shape=(self.n_rows, self.ns + self.nu)
        ).tocsc()
        perm = ids.data.astype(int) - 1  # CSC position -> slot
        slot_pos = np.empty_like(perm)
        slot_pos[perm] = np.arange(len(perm))
        self._pitch_pos = slot_pos[self._pitch_start : self._pitch_start + 2 * 2 * n * h].reshape(h, 2, 2 * n)
        self._coupling_pos = slot_pos[self._coupling_start : self._pitch_start].reshape(h - 1, 2, 4)
        self._A = sp.csc_matrix((np.asarray(vals)[perm], ids.indices, ids.indptr), shape=ids.shape)
        self._ax = self._A.data.copy()
        self._ax[self._coupling_pos] = 0.0
        self._pitch_flat = np.concatenate([self._pitch_pos.ravel(), self._coupling_pos.ravel()])  # what changes
        self._r_diag = np.tile(np.asarray(r_weights, dtype=float), n * h)
        self._prob: osqp.OSQP | None = None
        self._q_diag: np.ndarray | None = None
        self._lo = np.zeros(self.n_rows)
        self._hi = np.zeros(self.n_rows)
        force_rows = np.arange(self.ns, self.n_rows).reshape(h, n, 3)
        self._friction_rows = force_rows[..., :2].ravel()
        self._normal_rows = force_rows[..., 2]  # (H, n)
        self._lo[self._friction_rows] = -np.inf

    def solve(
        self,
        s0: np.ndarray,
        s_ref: np.ndarray,
        q_weights: np.ndarray,
        contact: np.ndarray,
        path: np.ndarray,
        footholds: np.ndarray,
        forces: np.ndarray | None = None,
        accuracy: float | None = None,
    ) -> QPSolution:
        """s0 (6,), references s_ref (H, 6) of s_1 .. s_H, state weights Q (6,), contact (H, n) bool,
        the planned path (H + 1, 6) the lever arms are taken from, footholds (H, n) [m], and the planned
        forces (H, 2 n) the pitch rows' CoM terms are taken from (``pitch_coupling``; None: none);
        ``accuracy``: OSQP's absolute and relative tolerance for this solve only."""
        n, h = self.body.n_feet, self.horizon
        a, b, c = discrete_blocks(self.body, path, footholds, self.dt)
        self._ax[self._pitch_pos] = -b[:, [2, 5], :]
        dyn = np.tile(c, h)
        dyn[:N_STATE] += a @ s0
        if forces is not None:
            e, d = pitch_coupling(self.body, path, forces, self.dt)
            self._ax[self._coupling_pos] = -e[1:]
            pitch = (N_STATE * np.arange(h)[:, None] + np.array([2, 5])).ravel()
            dyn[pitch] += d.ravel()
            dyn[[2, 5]] += e[0] @ s0[[0, 1, 3, 4]]
        else:
            self._ax[self._coupling_pos] = 0.0
        self._lo[: self.ns] = dyn
        self._hi[: self.ns] = dyn
        self._hi[self._normal_rows] = np.where(contact, self.u_max, 0.0)
        q_diag = np.tile(np.asarray(q_weights, dtype=float), h)
        q = np.concatenate([-2.0 * q_diag * s_ref.ravel(), np.zeros(self.nu)])
        if self._prob is None or not np.array_equal(q_diag, self._q_diag):
            self._q_diag = q_diag
            p = sp.diags(np.concatenate([2.0 * q_diag, 2.0 * self._r_diag])).tocsc()
            self._A.data[:] = self._ax
            self._prob = osqp.OSQP()
            self._prob.setup(p, q, self._A, self._lo, self._hi, **OSQP_SETTINGS)
        else:
            self._prob.update(q=q, l=self._lo, u=self._hi, Ax=self._ax[self._pitch_flat], Ax_idx=self._pitch_flat)
        if accuracy is not None:
            self._prob.update_settings(eps_abs=accuracy, eps_rel=accuracy)
        res = self._prob.solve(raise_error=False)
        if accuracy is not None:
            self._prob.update_settings(eps_abs=OSQP_SETTINGS["eps_abs"], eps_rel=OSQP_SETTINGS["eps_rel"])
        z = res.x
        states = np.vstack([s0, z[: self.ns].reshape(h, N_STATE)])
        return QPSolution(states, z[self.ns :].reshape(h, 2 * n), int(res.info.iter), str(res.info.status))
