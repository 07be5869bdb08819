"""Swing-foot trajectory: minimum-jerk in the plane, a lifted bump in height.

With swing phase ``s`` in [0, 1], lift-off ``p0`` and touchdown ``p1`` (3,) [m], step height ``h`` [m]::

    b(s) = 10 s^3 - 15 s^4 + 6 s^5            (b(0) = 0, b(1) = 1, zero velocity and acceleration at both)
    p(s) = p0 + b(s) (p1 - p0) + [0, 0, h * 64 s^3 (1 - s)^3]

Derivatives in time use ds/dt = 1 / T_swing.
"""

from __future__ import annotations

import numpy as np


def swing_point(
    p0: np.ndarray, p1: np.ndarray, height: float, s: float, duration: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(position (3,) [m], velocity (3,) [m/s], acceleration (3,) [m/s^2]) at swing phase ``s``."""
    s = min(max(s, 0.0), 1.0)
    rate = 1.0 / max(duration, 1e-6)
    b = 10 * s**3 - 15 * s**4 + 6 * s**5
    db = 30 * s**2 - 60 * s**3 + 30 * s**4
    ddb = 60 * s - 180 * s**2 + 120 * s**3
    bump = 64 * s**3 * (1 - s) ** 3
    dbump = 64 * (3 * s**2 * (1 - s) ** 3 - 3 * s**3 * (1 - s) ** 2)
    ddbump = 64 * (6 * s * (1 - s) ** 3 - 18 * s**2 * (1 - s) ** 2 + 6 * s**3 * (1 - s))
    delta = p1 - p0
    pos = p0 + b * delta
    vel = db * rate * delta
    acc = ddb * rate**2 * delta
    pos[2] += height * bump
    vel[2] += height * dbump * rate
    acc[2] += height * ddbump * rate**2
    return pos, vel, acc
