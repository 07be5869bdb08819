"""The pelvis orientation from the hips and the neck, whatever axes the file's root joint uses.

A capture file's root rotation follows its exporter's conventions (Mixamo's hips carry the rig's
rest rotation, Acclaim's root its ``axis``), so the heading is read from the body instead:

    y = unit(p_left_hip - p_right_hip)                 (the pelvis' left)
    x = unit(y x (p_neck - (p_left_hip + p_right_hip) / 2))   (forward: perpendicular to left and up)
    z = x x y                                            R = [x y z]  (columns), (T, 3, 3)

which is the frame of a pelvis facing +x with +z up at the rest pose, as the robot's pelvis is. The
heading (yaw) of a frame is ``atan2(x_y, x_x)`` [rad]. The frame's tilt mixes in the torso's lean
(the neck is not above the hips in a crouch), so a retargeter takes only its heading and keeps the
file root's roll and pitch (``with_heading``).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation


def pelvis_rotation(left_hip: np.ndarray, right_hip: np.ndarray, neck: np.ndarray) -> Rotation:
    """Rotations (T,) of the pelvis frame from (T, 3) hip and neck positions [m]."""
    y = left_hip - right_hip
    y /= np.linalg.norm(y, axis=-1, keepdims=True)
    up = neck - 0.5 * (left_hip + right_hip)
    x = np.cross(y, up)
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    z = np.cross(x, y)
    return Rotation.from_matrix(np.stack([x, y, z], axis=-1))


def heading(rotation: Rotation) -> np.ndarray:
    """(T,) yaw [rad] of the frames' x axes."""
    x = rotation.apply([1.0, 0.0, 0.0])
    return np.arctan2(x[..., 1], x[..., 0])


def with_heading(rotation: Rotation, yaw: np.ndarray) -> Rotation:
    """``rotation`` (T,) turned about the vertical so its heading is ``yaw`` (T,) [rad]; its tilt
    (roll and pitch relative to its own heading) is kept: ``Rz(yaw) Rz(-heading(R)) R``."""
    return Rotation.from_euler("z", (yaw - heading(rotation))[..., None]) * rotation
