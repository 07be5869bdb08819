"""The 2D (sagittal) single rigid body the data factory plans on.

State (6,) ``s = [x, z, theta, xdot, zdot, thetadot]``: the CoM's forward and vertical position [m], the
body's pitch [rad] (about +y, y to the left: positive pitches the nose down), and their rates. Input
(2 n,) the ground reaction forces of the n feet, ``u = [u_x1, u_z1, u_x2, u_z2, ...]``, in units of the
body's weight m g (scaled so that the QP is well conditioned: OSQP needs ~8x fewer iterations than
with forces in N; shared/notes/tvae.md). Feet stand on the ground, z = 0, at footholds p_i (x only).

Continuous dynamics (world frame; in 2D the inertia is one number, so no rotation enters)::

    xddot     = g sum_i u_xi
    zddot     = g sum_i u_zi - g
    thetaddot = (m g / I_yy) sum_i (r_zi u_xi - r_xi u_zi),     r_i = (p_i - x, 0 - z)

(the pitch torque is (r x f)_y = r_z f_x - r_x f_z). Discretised for the QP with the forces held over a
step ``dt`` and the lever arms r_i those of a planned CoM path (``discrete_blocks``): the exact solution
of the resulting double integrator, ``s_{k+1} = A s_k + B_k u_k + c`` with

    A = [[I, dt I], [0, I]],   B_k = [[dt^2 / 2 G_k], [dt G_k]],   c = [[dt^2 / 2 a_g], [dt a_g]],

G_k (3, 2 n) the map from scaled forces to accelerations above and a_g = (0, -g, 0). ``rollout`` then
integrates the continuous dynamics exactly (the lever arms following the CoM) with the planned
forces, in closed form, so that stored trajectories are consistent; the QP's states differ from it by
the linearisation's defect.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

GRAVITY = 9.81
N_STATE = 6


@dataclass(frozen=True)
class SagittalBody:
    """A robot as one rigid body in its sagittal plane.

    mass [kg]; inertia_yy [kg m^2] about the CoM; hip_x (n,) [m] each foot's hip ahead of the CoM along
    the body (a quadruped's front legs > 0, hind < 0); feet (n,) their names.
    """

    mass: float
    inertia_yy: float
    hip_x: np.ndarray
    feet: tuple[str, ...]

    @property
    def n_feet(self) -> int:
        return len(self.feet)

    def force_to_acceleration(self, com: np.ndarray, footholds: np.ndarray) -> np.ndarray:
        """G (H, 3, 2 n): (xddot, zddot, thetaddot) per unit scaled force, for planned CoM positions
        com (H, 2) = (x, z) [m] and footholds (H, n) [m] (x on the ground)."""
        horizon, n = footholds.shape
        r_x = footholds - com[:, :1]  # (H, n)
        r_z = np.broadcast_to(-com[:, 1:], (horizon, n))
        g = np.zeros((horizon, 3, 2 * n))
        g[:, 0, 0::2] = GRAVITY
        g[:, 1, 1::2] = GRAVITY
        k = self.mass * GRAVITY / self.inertia_yy
        g[:, 2, 0::2] = k * r_z
        g[:, 2, 1::2] = -k * r_x
        return g

    def derivative(self, s: np.ndarray, u: np.ndarray, footholds: np.ndarray) -> np.ndarray:
        """ds/dt (6,) of the continuous dynamics at state s (6,), scaled forces u (2 n,), footholds (n,)."""
        ux, uz = u[0::2], u[1::2]
        r_x, r_z = footholds - s[0], -s[1]
        return np.array(
            [
                s[3],
                s[4],
                s[5],
                GRAVITY * ux.sum(),
                GRAVITY * uz.sum() - GRAVITY,
                self.mass * GRAVITY / self.inertia_yy * float((r_z * ux - r_x * uz).sum()),
            ]
        )


def discrete_blocks(
    body: SagittalBody, path: np.ndarray, footholds: np.ndarray, dt: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A (6, 6), B (H, 6, 2 n), c (6,)) of the discretisation above about a planned path (H + 1, 6).

    The pitch rows use the lever arms the planned CoM has *during* each step, not at its start (over a
    20 ms step an a1 trotting at 0.8 m/s moves 1.6 cm over its feet: frozen at the start, the pitch
    rate is off by 0.05 rad/s after one step). With x(tau) = x + xdot tau + a tau^2 / 2 on the path
    (a from its next velocity), the pitch after a step weighs the lever arm by (h - tau), its rate
    uniformly, which gives the effective CoM positions ``x + xdot h / 3 + a h^2 / 12`` (pitch row) and
    ``x + xdot h / 2 + a h^2 / 6`` (rate row); the same for z. When the solution is the path, the
    linear model is the exact dynamics."""
    a = np.eye(N_STATE)
    a[0:3, 3:6] = dt * np.eye(3)
    pos, vel = path[:-1, 0:2], path[:-1, 3:5]
    acc = (path[1:, 3:5] - vel) / dt
    g_pitch = body.force_to_acceleration(pos + vel * dt / 3 + acc * dt * dt / 12, footholds)
    g_rate = body.force_to_acceleration(pos + vel * dt / 2 + acc * dt * dt / 6, footholds)
    b = np.concatenate([0.5 * dt * dt * g_pitch, dt * g_rate], axis=1)  # translation rows: the same in both
    a_g = np.array([0.0, -GRAVITY, 0.0])
    c = np.concatenate([0.5 * dt * dt * a_g, dt * a_g])
    return a, b, c


def pitch_coupling(
    body: SagittalBody, path: np.ndarray, forces: np.ndarray, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """The first-order terms of the pitch rows in the CoM, about a planned path (H + 1, 6) and planned
    forces (H, 2 n): (E (H, 2, 4), d (H, 2)) such that the pitch and pitch-rate rows read

        [theta, thetadot]_{k+1} = (A s_k)[2, 5] + B_k[2, 5] u_k + E_k [x, z, xdot, zdot]_k + d_k + c[2, 5].

    The torque sum_i (-z u_xi + (x - p_i) u_zi) is bilinear in the CoM and the forces; B_k (``discrete_blocks``)
    holds the forces' part at the path's CoM, E_k and d_k the CoM's part at the planned forces
    (z u ~ z_bar u + z u_bar - z_bar u_bar, the same for x): a Gauss-Newton step of the bilinear term, so
    that successive QPs converge quadratically instead of by re-freezing lever arms. Zero forces give
    zero terms (the first QP of a trajectory, which has none planned yet)."""
    ux, uz = forces[:, 0::2].sum(axis=1), forces[:, 1::2].sum(axis=1)  # (H,)
    pos, vel = path[:-1, 0:2], path[:-1, 3:5]
    acc = (path[1:, 3:5] - vel) / dt
    k = body.mass * GRAVITY / body.inertia_yy
    e = np.zeros((len(forces), 2, 4))
    d = np.zeros((len(forces), 2))
    # (row, weight of the row, lever = position + velocity * tau_v + acceleration * tau_a)
    for row, scale, tau_v, tau_a in ((0, 0.5 * dt * dt, dt / 3, dt * dt / 12), (1, dt, dt / 2, dt * dt / 6)):
        lever = pos + vel * tau_v + acc * tau_a  # (H, 2) the path's effective x, z
        e[:, row, 0] = scale * k * uz  # x_k
        e[:, row, 1] = -scale * k * ux  # z_k
        e[:, row, 2] = scale * k * uz * tau_v  # xdot_k
        e[:, row, 3] = -scale * k * ux * tau_v  # zdot_k
        # the frozen acceleration's part of the lever, minus the product at the planned point
        d[:, row] = (
            scale * k * (uz * acc[:, 0] * tau_a - ux * acc[:, 1] * tau_a - (uz * lever[:, 0] - ux * lever[:, 1]))
        )
    return e, d


def exact_step(body: SagittalBody, s: np.ndarray, u: np.ndarray, footholds: np.ndarray, dt: float) -> np.ndarray:
    """The state after one step of ``dt`` from s (..., 6) under scaled forces u (..., 2 n) held on
    footholds (..., n): the continuous dynamics in closed form (see ``rollout``)."""
    k = body.mass * GRAVITY / body.inertia_yy
    ux, uz = u[..., 0::2].sum(axis=-1), u[..., 1::2].sum(axis=-1)
    moment = (u[..., 1::2] * footholds).sum(axis=-1)
    ax, az = GRAVITY * ux, GRAVITY * uz - GRAVITY
    x, z, th, xd, zd, thd = (s[..., j] for j in range(N_STATE))
    h = dt
    c0 = uz * x - ux * z - moment
    c1 = uz * xd - ux * zd
    c2 = 0.5 * (uz * ax - ux * az)
    return np.stack(
        [
            x + xd * h + 0.5 * ax * h * h,
            z + zd * h + 0.5 * az * h * h,
            th + thd * h + k * (c0 * h**2 / 2 + c1 * h**3 / 6 + c2 * h**4 / 12),
            xd + ax * h,
            zd + az * h,
            thd + k * (c0 * h + c1 * h**2 / 2 + c2 * h**3 / 3),
        ],
        axis=-1,
    )


def rollout(body: SagittalBody, s0: np.ndarray, u: np.ndarray, footholds: np.ndarray, dt: float) -> np.ndarray:
    """States (..., H + 1, 6) from s0 (..., 6) under scaled forces u (..., H, 2 n) held over each step on
    footholds (..., H, n) [m]: the continuous dynamics integrated exactly, for a batch of trajectories
    at once (leading axes).

    With the forces constant over a step, x and z follow constant accelerations a_x = g U_x and
    a_z = g U_z - g (U = the sum over the feet), so the pitch acceleration is a quadratic in the time
    tau into the step, k (C0 + C1 tau + C2 tau^2) with k = m g / I_yy, P = sum_i u_zi p_i and
    C0 = U_z x - U_x z - P, C1 = U_z xdot - U_x zdot, C2 = (U_z a_x - U_x a_z) / 2, which integrates in
    closed form (no lever arm frozen, no integration error)."""
    s0, u, footholds = np.asarray(s0, dtype=float), np.asarray(u, dtype=float), np.asarray(footholds, dtype=float)
    horizon = u.shape[-2]
    out = np.empty((*u.shape[:-2], horizon + 1, N_STATE))
    out[..., 0, :] = s0
    for t in range(horizon):
        out[..., t + 1, :] = exact_step(body, out[..., t, :], u[..., t, :], footholds[..., t, :], dt)
    return out
