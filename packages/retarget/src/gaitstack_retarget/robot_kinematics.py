"""Pinocchio kinematics of a floating-base robot for retargeting: configurations, frames, limits."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from gaitstack import GaitstackError, RobotDescription, build_pinocchio_model


class RobotKinematics:
    """q layout (Pinocchio): [x, y, z, qx, qy, qz, qw, joints in tree order]."""

    def __init__(self, robot: RobotDescription) -> None:
        self.robot = robot
        self.model = build_pinocchio_model(robot)
        self.data = self.model.createData()
        names = list(self.model.names)[1:]
        self.q_index = np.array([self.model.joints[names.index(j) + 1].idx_q for j in robot.joint_names])
        self.v_index = np.array([self.model.joints[names.index(j) + 1].idx_v for j in robot.joint_names])
        self.limits = np.column_stack(
            [self.model.lowerPositionLimit[self.q_index], self.model.upperPositionLimit[self.q_index]]
        )  # (n, 2) [rad]

    def frame_id(self, name: str) -> int:
        if not self.model.existFrame(name):
            raise GaitstackError(
                f"robot '{self.robot.name}' has no frame '{name}'",
                where="mapping keypoints",
                choices=[f.name for f in self.model.frames],
                got=name,
            )
        return self.model.getFrameId(name)

    def configuration(self, root_pos: np.ndarray, root_wxyz: np.ndarray, joints: np.ndarray) -> np.ndarray:
        q = pin.neutral(self.model)
        q[:3] = root_pos
        q[3:7] = [root_wxyz[1], root_wxyz[2], root_wxyz[3], root_wxyz[0]]
        q[self.q_index] = joints
        return q

    def split(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(root_pos (3,), root quaternion (w, x, y, z), joints (n,)) of a configuration."""
        return q[:3].copy(), np.array([q[6], q[3], q[4], q[5]]), q[self.q_index].copy()

    def frame_positions(self, q: np.ndarray, frames: list[int]) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, q)
        return np.array([self.data.oMf[f].translation for f in frames])

    def trajectory_positions(self, qs: np.ndarray, frames: list[int]) -> np.ndarray:
        """(T, k, 3) world positions of frames along configurations (T, nq)."""
        return np.array([self.frame_positions(q, frames) for q in qs])

    def trajectory_points(self, qs: np.ndarray, frame_points: list[tuple[int, np.ndarray]]) -> np.ndarray:
        """(T, F, c, 3) world positions of points fixed in frames, (frame id, (c, 3) points in the
        frame [m]) each, the same count c for every frame, along configurations (T, nq)."""
        counts = {len(p) for _, p in frame_points}
        if len(counts) != 1:
            raise ValueError(f"every frame needs the same number of points, got {sorted(counts)}")
        out = np.empty((len(qs), len(frame_points), counts.pop(), 3))
        for t, q in enumerate(qs):
            pin.framesForwardKinematics(self.model, self.data, q)
            for i, (fid, points) in enumerate(frame_points):
                placement = self.data.oMf[fid]
                out[t, i] = placement.translation + points @ placement.rotation.T
        return out
