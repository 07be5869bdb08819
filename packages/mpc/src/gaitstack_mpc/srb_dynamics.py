"""Single-rigid-body dynamics of a legged robot, linearised about the planned yaw and footholds.

State (13,): ``x = [roll, pitch, yaw, p_x, p_y, p_z, w_x, w_y, w_z, v_x, v_y, v_z, g]`` with
angles [rad], CoM position p [m] and velocity v [m/s] in world, angular velocity w [rad/s] in world,
and gravity g = -9.81 m/s^2 carried as a state so the dynamics are linear. Input (3 n_feet,): the
ground reaction forces f_i [N] on the body, in world.

Continuous dynamics, for small roll and pitch (Di Carlo et al. 2018, "Dynamic locomotion in the MIT
Cheetah 3 through convex model-predictive control")::

    d/dt [Theta] = R_z(yaw)^T w
    d/dt [p]     = v
    d/dt [w]     = I_w^-1 sum_i r_i x f_i,     I_w = R_z I_body R_z^T,  r_i = p_foot_i - p
    d/dt [v]     = sum_i f_i / m + [0, 0, g]

Discretised with forward Euler at the MPC step ``dt``: ``A_d = I + A dt``, ``B_d = B dt``.
"""

from __future__ import annotations

import numpy as np

N_STATE = 13
GRAVITY = -9.81


def yaw_rotation(yaw: float) -> np.ndarray:
    """R_z(yaw) (3, 3)."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def skew(r: np.ndarray) -> np.ndarray:
    """[r]_x (3, 3) with [r]_x f = r x f."""
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def discrete_a(yaw: float, dt: float) -> np.ndarray:
    """A_d (13, 13) at planned yaw [rad] and step dt [s]."""
    a = np.eye(N_STATE)
    a[0:3, 6:9] += yaw_rotation(yaw).T * dt
    a[3:6, 9:12] += np.eye(3) * dt
    a[11, 12] += dt
    return a


def discrete_b(yaw: float, r: np.ndarray, mass: float, inertia_body: np.ndarray, dt: float) -> np.ndarray:
    """B_d (13, 3 n_feet) for foot positions relative to the CoM ``r`` (n_feet, 3) [m]."""
    rz = yaw_rotation(yaw)
    inv_iw = rz @ np.linalg.inv(inertia_body) @ rz.T
    n = len(r)
    b = np.zeros((N_STATE, 3 * n))
    for i in range(n):
        b[6:9, 3 * i : 3 * i + 3] = inv_iw @ skew(r[i]) * dt
        b[9:12, 3 * i : 3 * i + 3] = np.eye(3) / mass * dt
    return b


def yaw_rotations(yaw: np.ndarray) -> np.ndarray:
    """R_z for every yaw (H,) -> (H, 3, 3)."""
    c, s = np.cos(yaw), np.sin(yaw)
    out = np.zeros((len(yaw), 3, 3))
    out[:, 0, 0], out[:, 0, 1], out[:, 1, 0], out[:, 1, 1], out[:, 2, 2] = c, -s, s, c, 1.0
    return out


def skew_rows(r: np.ndarray) -> np.ndarray:
    """``[[r_1]_x  [r_2]_x ... [r_n]_x]`` of every step: (H, 3, 3 n) for foot offsets r (H, n, 3)."""
    horizon, n = r.shape[0], r.shape[1]
    sk = np.zeros((horizon, 3, n, 3))  # (step, row, foot, column)
    sk[:, 0, :, 1], sk[:, 0, :, 2] = -r[..., 2], r[..., 1]
    sk[:, 1, :, 0], sk[:, 1, :, 2] = r[..., 2], -r[..., 0]
    sk[:, 2, :, 0], sk[:, 2, :, 1] = -r[..., 1], r[..., 0]
    return sk.reshape(horizon, 3, 3 * n)


def discrete_blocks(
    yaw: np.ndarray, r: np.ndarray, mass: float, inertia_body_inv: np.ndarray, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """A_d (H, 13, 13) and B_d (H, 13, 3 n) for planned yaws (H,) and foot offsets r (H, n, 3);
    the vectorised form of :func:`discrete_a` / :func:`discrete_b`."""
    horizon, n = r.shape[0], r.shape[1]
    rz = yaw_rotations(yaw)  # (H, 3, 3)
    a = np.tile(np.eye(N_STATE), (horizon, 1, 1))
    a[:, 0:3, 6:9] += np.transpose(rz, (0, 2, 1)) * dt
    a[:, 3:6, 9:12] += np.eye(3) * dt
    a[:, 11, 12] += dt
    inv_iw = rz @ inertia_body_inv @ np.transpose(rz, (0, 2, 1))  # (H, 3, 3)
    b = np.zeros((horizon, N_STATE, 3 * n))
    b[:, 6:9, :] = (inv_iw @ skew_rows(r)) * dt
    for i in range(n):
        b[:, 9:12, 3 * i : 3 * i + 3] = np.eye(3) / mass * dt
    return a, b
