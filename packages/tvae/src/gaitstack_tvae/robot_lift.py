"""Sagittal trajectories lifted onto the quadruped: joint angles, joint torques and proprioceptive frames.

For each frame k of a trajectory (states (H + 1, 6), forces (H, 2 n), contact (H, n), footholds (H, n)):

- the base (trunk origin) from the CoM: ``base = com - R_y(theta) c_b`` (c_b the CoM in the base frame at
  the stand pose), its velocity ``v_com - omega x R c_b``;
- the feet: a stance foot on its foothold, at the foot's radius above the ground, beside its hip; a swing
  foot from where it lifted off to where it lands (the footholds before and after; at the trajectory's
  ends the hip's neutral points), ``x = x0 + (x1 - x0)(3 s^2 - 2 s^3)`` and a bump ``16 s^2 (1 - s)^2``
  of ``clearance`` (s the swing's progress, both with zero speed at lift-off and touch-down);
- joint angles by the legs' closed-form inverse kinematics (``leg_kinematics``), rates by central
  differences;
- joint torques ``tau = J^T (-f)`` in stance (f the ground's force on the foot, m g (u_x, 0, u_z)), and
  ``tau = J^T m_swing (a_foot - g)`` in swing (shared/notes/tvae.md), J the foot's Jacobian in the world;
- the decoder's target ``tau_policy = tau + kp (q - q_default) + kd qdot``: what the latent policy's
  torque law ``tau_dec + kp (q_default - q) - kd qdot`` (kp 80, kd 2) needs from the decoder to apply
  ``tau`` on the plan (the swing's motion comes from it: the swing feed-forward alone is a few N m);
- the proprioceptive frame (23,): joint angles (12), the base's velocity (3) and angular velocity (3) in
  its frame, gravity in its frame (3), the gait clock (sin, cos of 2 pi phase). The TVAE's input is three
  consecutive frames, 3 x 23 = 69 (the issue's "69" read as the paper's code sketch reads it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from gaitstack import RobotDescription

from gaitstack_tvae.body_from_robot import standing
from gaitstack_tvae.leg_kinematics import LegGeometry, inverse, jacobian, leg_geometry
from gaitstack_tvae.sagittal_srb import GRAVITY
from gaitstack_tvae.trajectory_planner import TrajectorySpec

PROPRIO = 23


@dataclass(frozen=True)
class RobotLift:
    geometry: LegGeometry
    com_offset: np.ndarray  # (3,) the CoM in the base frame at the stand pose [m]
    mass: float  # [kg]
    swing_mass: float  # [kg] effective mass of a swinging foot (calf and foot)
    torque_limits: np.ndarray  # (n_joints,) [N m]
    n_joints: int
    q_default: np.ndarray  # (n_joints,) the torque law's pose [rad]
    law_kp: float  # the torque law's stiffness [N m/rad]
    law_kd: float  # its damping [N m s/rad]


def robot_lift(robot: RobotDescription, kp: float = 80.0, kd: float = 2.0, pose: str = "stand") -> RobotLift:
    model, data, com = standing(robot)
    masses = model.body_mass[1:]
    base = model.body(robot.config.base_body).id
    offset = data.xmat[base].reshape(3, 3).T @ (com - data.xpos[base])
    knee = model.jnt_bodyid[model.joint(robot.joint_names[robot.group_indices(robot.foot_names[0])[2]]).id]
    swing = float(model.body_subtreemass[knee])
    return RobotLift(
        leg_geometry(robot),
        offset,
        float(masses.sum()),
        swing,
        robot.torque_limits,
        robot.n_joints,
        robot.pose(pose),
        kp,
        kd,
    )


def _ry(theta: np.ndarray) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    out = np.zeros((*np.shape(theta), 3, 3))
    out[..., 0, 0], out[..., 0, 2], out[..., 1, 1], out[..., 2, 0], out[..., 2, 2] = c, s, 1.0, -s, c
    return out


def foot_tracks(
    states: np.ndarray,
    contact: np.ndarray,
    footholds: np.ndarray,
    hip_x: np.ndarray,
    spec: TrajectorySpec,
    dt: float,
    clearance: float,
) -> tuple[np.ndarray, np.ndarray]:
    """(x (H + 1, n), height above the foot's stance height (H + 1, n)) of every foot at every frame."""
    horizon, n = contact.shape
    frames = np.arange(horizon + 1)
    frame_contact = np.vstack([contact, contact[-1:]])
    stance_steps = spec.duty * spec.period / dt
    swing_steps = (1.0 - spec.duty) * spec.period / dt
    x = np.zeros((horizon + 1, n))
    lift = np.zeros((horizon + 1, n))
    for i in range(n):
        hip = states[:, 0] + np.cos(states[:, 2]) * hip_x[i]

        def hip_at(step: float, hip: np.ndarray = hip) -> float:
            if step < 0:
                return float(hip[0] + spec.speed * step * dt)
            if step > horizon:
                return float(hip[-1] + spec.speed * (step - horizon) * dt)
            return float(np.interp(step, frames, hip))

        column = frame_contact[:, i]
        held = np.concatenate([footholds[:, i], footholds[-1:, i]])
        x[column, i] = held[column]
        edges = np.flatnonzero(np.diff(np.concatenate([[1], column.astype(np.int8), [1]])))
        for a, b in zip(edges[0::2], edges[1::2], strict=True):  # swing frames [a, b)
            start = b - swing_steps if a == 0 else a - 1.0
            end = a + swing_steps if b == horizon + 1 else float(b)
            x0 = float(held[a - 1]) if a > 0 else hip_at(start - stance_steps / 2)
            x1 = float(held[b]) if b <= horizon else hip_at(end + stance_steps / 2)
            s = np.clip((frames[a:b] - start) / max(end - start, 1e-9), 0.0, 1.0)
            x[a:b, i] = x0 + (x1 - x0) * (3 * s**2 - 2 * s**3)
            lift[a:b, i] = clearance * 16.0 * s**2 * (1.0 - s) ** 2
    return x, lift


def lift_trajectory(
    lift: RobotLift,
    hip_x: np.ndarray,
    spec: TrajectorySpec,
    states: np.ndarray,
    forces: np.ndarray,
    contact: np.ndarray,
    footholds: np.ndarray,
    dt: float,
    clearance: float,
) -> dict[str, np.ndarray]:
    """The robot's frames of one trajectory, H of them (frame k at the start of step k): ``q`` (H, J),
    ``qd`` (H, J), ``tau``, ``tau_policy`` (H, J) [N m], ``proprio`` (H, 23), ``base`` (H, 6) = the trunk origin's
    (x, z, pitch, xdot, zdot, pitch rate)."""
    g = lift.geometry
    horizon, n = contact.shape
    rot = _ry(states[:, 2])  # (H + 1, 3, 3) base to world
    com = np.stack([states[:, 0], np.zeros(horizon + 1), states[:, 1]], axis=1)
    omega = np.stack([np.zeros(horizon + 1), states[:, 5], np.zeros(horizon + 1)], axis=1)
    arm = rot @ lift.com_offset  # (H + 1, 3)
    base = com - arm
    v_com = np.stack([states[:, 3], np.zeros(horizon + 1), states[:, 4]], axis=1)
    v_base = v_com - np.cross(omega, arm)
    x, bump = foot_tracks(states, contact, footholds, hip_x, spec, dt, clearance)
    feet = np.zeros((horizon + 1, n, 3))
    feet[..., 0] = x
    feet[..., 1] = g.hip[:, 1] + g.lateral
    feet[..., 2] = g.foot_radius + bump
    feet_base = np.einsum("tji,tnj->tni", rot, feet - base[:, None, :])  # R^T (p - base)
    legs = inverse(g, feet_base)  # (H + 1, n, 3)
    q = np.zeros((horizon + 1, lift.n_joints))
    q[:, g.joints.ravel()] = legs.reshape(horizon + 1, -1)
    qd = np.gradient(q, dt, axis=0)
    jac = np.einsum("tij,tnjk->tnik", rot, jacobian(g, legs))  # (H + 1, n, 3, 3) in the world
    force = np.zeros((horizon, n, 3))
    weight = lift.mass * GRAVITY
    force[..., 0] = forces[:, 0::2] * weight
    force[..., 2] = forces[:, 1::2] * weight
    foot_acc = np.gradient(np.gradient(feet, dt, axis=0), dt, axis=0)[:horizon]
    swing_push = lift.swing_mass * (foot_acc - np.array([0.0, 0.0, -GRAVITY]))
    push = np.where(contact[..., None], -force, swing_push)  # what the leg exerts at the foot, (H, n, 3)
    leg_tau = np.einsum("tnik,tni->tnk", jac[:horizon], push)
    tau = np.zeros((horizon, lift.n_joints))
    tau[:, g.joints.ravel()] = leg_tau.reshape(horizon, -1)
    phase = 2 * np.pi * (dt * np.arange(horizon) / spec.period + spec.phase0)
    rot_t = np.transpose(rot[:horizon], (0, 2, 1))
    proprio = np.concatenate(
        [
            q[:horizon],
            np.einsum("tij,tj->ti", rot_t, v_base[:horizon]),
            np.einsum("tij,tj->ti", rot_t, omega[:horizon]),
            np.einsum("tij,j->ti", rot_t, np.array([0.0, 0.0, -1.0])),
            np.sin(phase)[:, None],
            np.cos(phase)[:, None],
        ],
        axis=1,
    )
    base_out = np.stack(
        [
            base[:horizon, 0],
            base[:horizon, 2],
            states[:horizon, 2],
            v_base[:horizon, 0],
            v_base[:horizon, 2],
            states[:horizon, 5],
        ],
        axis=1,
    )
    # what a policy's torque law tau = tau_dec + kp (q_default - q) - kd qdot must add to hold the plan:
    # at the plan it then applies tau, the PD's pull toward the default pose cancelled
    tau_policy = tau + lift.law_kp * (q[:horizon] - lift.q_default) + lift.law_kd * qd[:horizon]
    return {
        "q": q[:horizon],
        "qd": qd[:horizon],
        "tau": tau,
        "tau_policy": tau_policy,
        "proprio": proprio,
        "base": base_out,
    }
