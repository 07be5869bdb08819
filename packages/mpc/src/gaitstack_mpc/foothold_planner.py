"""Footholds: the Raibert heuristic plus a capture-point velocity correction.

For leg i with hip (shoulder) position h_i in world, base velocity v and commanded velocity v_d in
world, yaw rate command w_d, stance time T_st and CoM height z [m]::

    p_i = h_i(t_touchdown) + v_d T_st / 2 + sqrt(z / g) (v - v_d) + (z / (2 g)) (v x [0, 0, w_d])

``h_i(t_touchdown)`` rotates the hip about the base by the yaw the command turns during the
remaining swing, and moves it with v over that time. The correction is clipped to ``max_offset``.
"""

from __future__ import annotations

import numpy as np

from gaitstack_mpc.srb_dynamics import yaw_rotation

G = 9.81


def plan_foothold(
    hip_body: np.ndarray,
    base_pos: np.ndarray,
    yaw: float,
    v: np.ndarray,
    v_des: np.ndarray,
    yaw_rate_des: float,
    stance_time: float,
    time_to_touchdown: float,
    height: float,
    ground_z: float,
    max_offset: float = 0.15,
) -> np.ndarray:
    """Touchdown point (3,) [m] in world; ``hip_body`` (3,) is the hip in the base frame (yaw only)."""
    yaw_td = yaw + yaw_rate_des * time_to_touchdown
    hip = base_pos + v * time_to_touchdown + yaw_rotation(yaw_td) @ hip_body
    correction = v_des * stance_time / 2 + np.sqrt(height / G) * (v - v_des)
    # v x [0, 0, w_d] = [v_y w_d, -v_x w_d, 0]
    correction = correction + height / (2 * G) * np.array([v[1] * yaw_rate_des, -v[0] * yaw_rate_des, 0.0])
    correction[:2] = np.clip(correction[:2], -max_offset, max_offset)
    target = hip + correction
    target[2] = ground_z
    return target
