"""The convex MPC problem, independent of how it is handed to a solver.

minimise    sum_{k=1..H} (x_k - x_ref,k)^T Q (x_k - x_ref,k) + sum_{k=0..H-1} u_k^T R u_k
subject to  x_{k+1} = A_k x_k + B_k u_k                     (A_k at planned yaw_k, B_k at footholds r_k)
            -mu f_z <= f_x <= mu f_z,  -mu f_z <= f_y <= mu f_z
            c_ik f_min <= f_z <= c_ik f_max                 (c_ik = 1 stance, 0 swing: zero force)

Shapes: x0 (13,), x_ref (H, 13), r (H, n_feet, 3) [m], contact (H, n_feet) bool, yaw (H,) [rad].
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from gaitstack_mpc.srb_dynamics import discrete_blocks


@dataclass(frozen=True)
class MPCWeights:
    q: np.ndarray  # (13,) state weights
    r: float  # input weight (same on every force component)
    mu: float  # friction coefficient of the pyramid [-]
    f_min: float  # [N] minimum normal force of a stance foot
    f_max: float  # [N] maximum normal force of a stance foot


@dataclass(frozen=True)
class MPCInstance:  # noqa: PLR0902
    x0: np.ndarray
    x_ref: np.ndarray
    r: np.ndarray
    contact: np.ndarray
    yaw: np.ndarray
    dt: float
    mass: float
    inertia: np.ndarray

    @property
    def horizon(self) -> int:
        return len(self.x_ref)

    @property
    def n_feet(self) -> int:
        return self.r.shape[1]

    @cached_property
    def blocks(self) -> tuple[np.ndarray, np.ndarray]:
        """(A_d (H, 13, 13), B_d (H, 13, 3 n)) of every step, computed once."""
        return discrete_blocks(self.yaw, self.r, self.mass, np.linalg.inv(self.inertia), self.dt)

    def a(self, k: int) -> np.ndarray:
        return self.blocks[0][k]

    def b(self, k: int) -> np.ndarray:
        return self.blocks[1][k]

    def rollout(self, u: np.ndarray) -> np.ndarray:
        """States x_1..x_H (H, 13) under forces u (H, 3 n_feet)."""
        x = self.x0
        out = []
        for k in range(self.horizon):
            x = self.a(k) @ x + self.b(k) @ u[k]
            out.append(x)
        return np.array(out)

    def cost(self, u: np.ndarray, w: MPCWeights) -> float:
        e = self.rollout(u) - self.x_ref
        return float(np.sum(e * e * w.q) + w.r * np.sum(u * u))

    def constraint_violation(self, u: np.ndarray, w: MPCWeights) -> float:
        """Largest violation [N] of the friction pyramid and normal-force bounds by u (H, 3 n_feet)."""
        f = u.reshape(self.horizon, self.n_feet, 3)
        fz = f[..., 2]
        c = self.contact.astype(float)
        worst = max(
            np.max(np.abs(f[..., 0]) - w.mu * fz),
            np.max(np.abs(f[..., 1]) - w.mu * fz),
            np.max(c * w.f_min - fz),
            np.max(fz - c * w.f_max),
        )
        return float(max(worst, 0.0))
