"""A quadruped's sagittal rigid body from its MJCF: mass, pitch inertia, hips along the body.

At the robot's ``stand`` pose (standing on the ground, joints at robot.toml's stand pose): the total
mass, the composite inertia about the whole-body CoM's y axis (every body's inertia rotated to the
world plus m d^2, MuJoCo's ``mj_forward`` quantities), and for each foot the x of its leg's first
joint relative to the CoM (the hip), in robot.toml's foot order.
"""

from __future__ import annotations

import mujoco
import numpy as np
from gaitstack import GaitstackError, RobotDescription, get_registry

from gaitstack_tvae.contact_schedule import FEET
from gaitstack_tvae.sagittal_srb import SagittalBody


def robot_description(name: str, where: str = "robot") -> RobotDescription:
    return RobotDescription.from_folder(get_registry().get("robots", name, where=where).folder)


def standing(robot: RobotDescription) -> tuple[mujoco.MjModel, mujoco.MjData, np.ndarray]:
    """(model, data, whole-body CoM (3,) [m]) of the robot's MJCF at its ``stand`` pose, forward-computed."""
    model = mujoco.MjModel.from_xml_path(str(robot.mjcf_path))
    data = mujoco.MjData(model)
    stand = robot.pose("stand")
    for j, name in enumerate(robot.joint_names):
        data.qpos[model.jnt_qposadr[model.joint(name).id]] = stand[j]
    mujoco.mj_forward(model, data)
    masses = model.body_mass[1:]
    return model, data, (masses[:, None] * data.xipos[1:]).sum(axis=0) / masses.sum()


def sagittal_body(robot: RobotDescription) -> SagittalBody:
    feet = tuple(robot.foot_names)
    if feet != FEET:
        raise GaitstackError(
            f"robot '{robot.name}' has feet {list(feet)}; the trot and bound schedules are written for a "
            f"quadruped's {list(FEET)}",
            where="robot",
            fix="Use a quadruped whose robot.toml names its feet FR, FL, RR, RL in that order (a1, aliengo)",
        )
    model, data, com = standing(robot)
    masses = model.body_mass[1:]
    inertia_yy = 0.0
    for b in range(1, model.nbody):
        rot = data.ximat[b].reshape(3, 3)
        inertia = rot @ np.diag(model.body_inertia[b]) @ rot.T
        d = data.xipos[b] - com
        inertia_yy += inertia[1, 1] + model.body_mass[b] * (d[0] ** 2 + d[2] ** 2)
    hip_x = []
    for foot in feet:
        first = robot.group_indices(foot)[0]
        joint = model.joint(robot.joint_names[first]).id
        hip_x.append(float(data.xanchor[joint][0] - com[0]))
    return SagittalBody(float(masses.sum()), float(inertia_yy), np.array(hip_x), feet)
