"""Analytic kinematics of a quadruped's 3-DoF legs (abduction about x, then hip and knee about y), the
Unitree layout of a1 and aliengo, with the geometry read from the robot's MJCF.

In the base frame, leg i's foot is

    p = hip_i + R_x(q1) ( [0, d_i, 0] + R_y(q2) ( [0, 0, -l1] + R_y(q3) [0, 0, -l2] ) )

(hip_i the abduction joint, d_i the thigh's signed lateral offset, l1 the thigh, l2 the calf to the foot
site). ``inverse`` solves it in closed form, knee bent backwards (q3 < 0, as a1's joint range is);
``jacobian`` gives dp/dq (3, 3) in the base frame. A hand-written few lines: the legs' closed form is
exact and vectorises over a whole trajectory, where an iterative IK per frame would cost ~10x more.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from gaitstack import GaitstackError, RobotDescription


@dataclass(frozen=True)
class LegGeometry:
    hip: np.ndarray  # (n, 3) abduction joints in the base frame [m]
    lateral: np.ndarray  # (n,) signed lateral offset of each thigh from its abduction joint [m]
    thigh: float  # l1 [m]
    calf: float  # l2 [m], knee to the foot site
    foot_radius: float  # [m] the foot site's height above the ground in stance
    joints: np.ndarray  # (n, 3) indices of each leg's (abduction, hip, knee) in the robot's joint vector


def leg_geometry(robot: RobotDescription) -> LegGeometry:
    model = mujoco.MjModel.from_xml_path(str(robot.mjcf_path))
    hips, lateral, thighs, calves, joints = [], [], [], [], []
    for foot, site in zip(robot.foot_names, robot.foot_sites, strict=True):
        index = robot.group_indices(foot)
        names = [robot.joint_names[i] for i in index]
        if len(names) != 3:
            raise GaitstackError(
                f"leg '{foot}' of robot '{robot.name}' has {len(names)} joints; the analytic legs are 3-DoF "
                "(abduction, hip, knee)",
                where=f"{robot.name}/robot.toml: joint_groups.{foot}",
            )
        bodies = [model.jnt_bodyid[model.joint(n).id] for n in names]
        hips.append(model.body_pos[bodies[0]].copy())
        lateral.append(float(model.body_pos[bodies[1]][1]))
        thighs.append(float(np.linalg.norm(model.body_pos[bodies[2]])))
        site_id = model.site(site).id
        offset = model.site_pos[site_id].copy()
        b = model.site_bodyid[site_id]
        while b != bodies[2]:
            offset += model.body_pos[b]
            b = model.body_parentid[b]
        calves.append(float(np.linalg.norm(offset)))
        joints.append(index)
    foot_geom = model.geom(robot.foot_geoms[0])
    return LegGeometry(
        np.array(hips),
        np.array(lateral),
        float(np.mean(thighs)),
        float(np.mean(calves)),
        float(foot_geom.size[0]),
        np.array(joints),
    )


def _rx(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    out = np.zeros((*np.shape(a), 3, 3))
    out[..., 0, 0] = 1.0
    out[..., 1, 1], out[..., 1, 2], out[..., 2, 1], out[..., 2, 2] = c, -s, s, c
    return out


def forward(g: LegGeometry, q: np.ndarray) -> np.ndarray:
    """Feet (..., n, 3) in the base frame for leg angles q (..., n, 3)."""
    q1, q2, q3 = q[..., 0], q[..., 1], q[..., 2]
    x = -g.thigh * np.sin(q2) - g.calf * np.sin(q2 + q3)
    z = -g.thigh * np.cos(q2) - g.calf * np.cos(q2 + q3)
    local = np.stack([x, np.broadcast_to(g.lateral, x.shape), z], axis=-1)
    return g.hip + np.einsum("...ij,...j->...i", _rx(q1), local)


def inverse(g: LegGeometry, feet: np.ndarray) -> np.ndarray:
    """Leg angles (..., n, 3) that put the feet at (..., n, 3) in the base frame (out of reach: the leg
    stretched toward the point, the knee at its straightest)."""
    p = feet - g.hip
    px, py, pz = p[..., 0], p[..., 1], p[..., 2]
    d = np.broadcast_to(g.lateral, px.shape)
    length = np.sqrt(np.maximum(py * py + pz * pz - d * d, 1e-9))  # the leg's length in its plane
    q1 = np.arctan2(pz, py) - np.arctan2(-length, d)
    q1 = (q1 + np.pi) % (2 * np.pi) - np.pi
    cos_knee = (px * px + length * length - g.thigh**2 - g.calf**2) / (2 * g.thigh * g.calf)
    q3 = -np.arccos(np.clip(cos_knee, -1.0, 1.0))
    a, b = g.thigh + g.calf * np.cos(q3), g.calf * np.sin(q3)
    q2 = np.arctan2(-a * px - b * length, -b * px + a * length)
    return np.stack([q1, q2, q3], axis=-1)


def jacobian(g: LegGeometry, q: np.ndarray) -> np.ndarray:
    """dp/dq (..., n, 3, 3) of each foot in the base frame (columns: abduction, hip, knee)."""
    q1, q2 = q[..., 0], q[..., 1]
    rx = _rx(q1)
    foot = forward(g, q) - g.hip  # from the abduction joint
    knee_local = np.stack([-g.thigh * np.sin(q2), np.broadcast_to(g.lateral, q2.shape), -g.thigh * np.cos(q2)], axis=-1)
    thigh_local = np.stack([np.zeros_like(q2), np.broadcast_to(g.lateral, q2.shape), np.zeros_like(q2)], axis=-1)
    knee = np.einsum("...ij,...j->...i", rx, knee_local)
    thigh = np.einsum("...ij,...j->...i", rx, thigh_local)
    x_axis = np.broadcast_to(np.array([1.0, 0.0, 0.0]), foot.shape)
    y_axis = rx[..., :, 1]  # the hip's and knee's axis after abduction
    return np.stack([np.cross(x_axis, foot), np.cross(y_axis, foot - thigh), np.cross(y_axis, foot - knee)], axis=-1)
