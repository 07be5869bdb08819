"""Fitness and cost functions for gait tuners, on one episode's trajectory.

Shapes: ``base_pos`` (T, 3) [m], ``base_vel`` (T, 3) [m/s], ``rpy`` (T, 3) [rad]; ``dt`` [s].
Fitness is maximised, cost minimised; ``fell`` episodes get ``fall_penalty`` instead.
"""

from __future__ import annotations

import numpy as np

G = 9.81


def distance_minus_deviation(
    base_pos: np.ndarray, w_y: float = 1.0, w_z: float = 1.0, fell: bool = False, fall_penalty: float = -100.0
) -> float:
    """x_T - x_0 - w_y mean|y_t - y_0| - w_z mean|z_t - z_0|  [m]."""
    if fell:
        return fall_penalty
    d = base_pos - base_pos[0]
    return float(d[-1, 0] - w_y * np.abs(d[:, 1]).mean() - w_z * np.abs(d[:, 2]).mean())


def distance_over_time(
    base_pos: np.ndarray,
    base_vel: np.ndarray,
    dt: float,
    w_lateral: float = 1.0,
    w_vertical: float = 1.0,
    w_velocity_change: float = 0.1,
    fell: bool = False,
    fall_penalty: float = -100.0,
) -> float:
    """(x_T - x_0) / T - w_lat mean(y - y0)^2 - w_vert mean(z - z0)^2 - w_dv mean|v_t - v_t-1|  [m/s]."""
    if fell:
        return fall_penalty
    d = base_pos - base_pos[0]
    duration = max(dt * (len(base_pos) - 1), dt)
    dv = np.linalg.norm(np.diff(base_vel, axis=0), axis=1).mean() if len(base_vel) > 1 else 0.0
    return float(
        d[-1, 0] / duration
        - w_lateral * np.mean(d[:, 1] ** 2)
        - w_vertical * np.mean(d[:, 2] ** 2)
        - w_velocity_change * dv
    )


def orientation_penalized(
    base_pos: np.ndarray, rpy: np.ndarray, w_orientation: float = 1.0, fell: bool = False, fall_penalty: float = -100.0
) -> float:
    """x_T - x_0 - w_o mean(roll^2 + pitch^2)."""
    if fell:
        return fall_penalty
    return float(base_pos[-1, 0] - base_pos[0, 0] - w_orientation * np.mean(rpy[:, 0] ** 2 + rpy[:, 1] ** 2))


def mechanical_power(tau: np.ndarray, qd: np.ndarray, positive_only: bool = False) -> np.ndarray:
    """Actuator power per step (T,) [W]: sum_j |tau_j qd_j| (or only the positive work when asked)."""
    p = tau * qd
    return np.sum(np.maximum(p, 0.0) if positive_only else np.abs(p), axis=-1)


def specific_resistance(mean_power: float, mass: float, mean_speed: float) -> float:
    """f_sr = P_av / (m g v_av) [-]; infinite when the robot does not move."""
    return float(mean_power / (mass * G * mean_speed)) if mean_speed > 1e-9 else float("inf")


def speed_weighted_resistance(mean_power: float, mass: float, mean_speed: float) -> float:
    """f_v = P_av / (m g v_av^3) [s^2/m^2]: favours speed more than f_sr."""
    return float(mean_power / (mass * G * mean_speed**3)) if mean_speed > 1e-9 else float("inf")
