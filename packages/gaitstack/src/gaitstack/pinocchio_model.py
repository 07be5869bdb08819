"""Pinocchio models built from the same MJCF that MuJoCo simulates.

Pinocchio orders the configuration like MuJoCo (depth-first over the body tree), but a free
joint's quaternion is (x, y, z, w) in Pinocchio and (w, x, y, z) in MuJoCo; and Pinocchio's
free-flyer velocity is (v_body, omega_body) where MuJoCo's is (v_world, omega_body).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from gaitstack.errors import RobotModelError
from gaitstack.robot import RobotDescription


def build_pinocchio_model(robot: RobotDescription) -> pin.Model:
    """``pin.Model`` parsed from the robot's MJCF (sites become operational frames)."""
    try:
        return pin.buildModelFromMJCF(str(robot.mjcf_path))
    except Exception as exc:
        raise RobotModelError(f"Pinocchio cannot parse the MJCF: {exc}", where=str(robot.mjcf_path)) from None


def mujoco_to_pinocchio_q(qpos: np.ndarray, base_qpos: int = 0) -> np.ndarray:
    """MuJoCo qpos (nq,) -> Pinocchio q (nq,): reorders the free joint's quaternion wxyz -> xyzw."""
    q = np.array(qpos, dtype=float)
    w, x, y, z = qpos[base_qpos + 3 : base_qpos + 7]
    q[base_qpos + 3 : base_qpos + 7] = [x, y, z, w]
    return q


def joint_names(model: pin.Model) -> list[str]:
    """Names of Pinocchio's joints in configuration order, without 'universe'."""
    return list(model.names)[1:]


def frame_positions(model: pin.Model, data: pin.Data, q: np.ndarray, frames: list[str]) -> np.ndarray:
    """World positions (k, 3) [m] of named frames at configuration ``q``."""
    pin.framesForwardKinematics(model, data, q)
    out = []
    for name in frames:
        if not model.existFrame(name):
            raise RobotModelError(
                f"Pinocchio model has no frame '{name}'", choices=[f.name for f in model.frames], got=name
            )
        out.append(data.oMf[model.getFrameId(name)].translation.copy())
    return np.array(out)
