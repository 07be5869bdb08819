"""Keypoint inverse kinematics with Pinocchio: damped least squares with joint limits.

Per frame, from the seed configuration q0 (the joint-space mapping: a cold start lands on wrong arm
solutions), iterate

    e   = [w_p (p*_i - p_i(q)) ..., w_R log(R*_pelvis R_pelvis(q)^T), w_reg (q0 - q)_joints]
    dq  = (J^T J + lambda I)^-1 J^T e
    q  <- clamp(integrate(q, dq), joint limits)

with J the matching stack of world-aligned frame Jacobians. Joint limits are hard: every iterate is
projected onto them (so the result never violates a limit). Pinocchio does the kinematics; the
solver loop is a few lines of numpy since the problem is small (28 DoF, 5 keypoints).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from gaitstack_retarget.robot_kinematics import RobotKinematics


@dataclass(frozen=True)
class IKWeights:
    position: float = 10.0
    feet: float = 20.0
    orientation: float = 2.0
    regularization: float = 0.05
    damping: float = 1e-4
    iterations: int = 30
    tolerance: float = 1e-5


class KeypointIK:
    def __init__(
        self,
        kin: RobotKinematics,
        frames: list[str],
        foot_frames: list[str],
        root_frame: str,
        weights: IKWeights | None = None,
    ) -> None:
        self.kin = kin
        self.frames = [kin.frame_id(f) for f in frames]
        self.foot = {kin.frame_id(f) for f in foot_frames}
        self.root = kin.frame_id(root_frame)
        self.w = weights or IKWeights()
        nq = kin.model.nq
        self._lo = np.full(nq, -np.inf)
        self._hi = np.full(nq, np.inf)
        self._lo[kin.q_index], self._hi[kin.q_index] = kin.limits[:, 0], kin.limits[:, 1]

    def solve(
        self,
        q0: np.ndarray,
        targets: np.ndarray,
        root_rot: np.ndarray | None,
        foot_rot: dict[int, np.ndarray] | None = None,
    ) -> tuple[np.ndarray, int]:
        """Configuration matching ``targets`` (k, 3) [m] for the frames, seeded by ``q0``; returns it
        and the iterations used. ``root_rot`` (3, 3) targets the root frame's orientation;
        ``foot_rot`` {frame id: (3, 3)} optional foot orientations (flat feet in stance)."""
        model, data, w = self.kin.model, self.kin.data, self.w
        q = np.clip(q0.copy(), self._lo, self._hi)
        frame_ref = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        joints_v = self.kin.v_index
        it = 0
        for it in range(1, w.iterations + 1):  # noqa: B007 (the count is reported after the loop)
            pin.forwardKinematics(model, data, q)
            pin.updateFramePlacements(model, data)
            pin.computeJointJacobians(model, data, q)
            rows, errs = [], []
            for fid, target in zip(self.frames, targets):
                weight = w.feet if fid in self.foot else w.position
                rows.append(weight * pin.getFrameJacobian(model, data, fid, frame_ref)[:3])
                errs.append(weight * (target - data.oMf[fid].translation))
            orientations = [(self.root, root_rot)] if root_rot is not None else []
            orientations += list((foot_rot or {}).items())
            for fid, rot in orientations:
                rows.append(w.orientation * pin.getFrameJacobian(model, data, fid, frame_ref)[3:])
                errs.append(w.orientation * pin.log3(rot @ data.oMf[fid].rotation.T))
            reg = np.zeros((len(joints_v), model.nv))
            reg[np.arange(len(joints_v)), joints_v] = w.regularization
            rows.append(reg)
            errs.append(w.regularization * (q0[self.kin.q_index] - q[self.kin.q_index]))
            jac, err = np.vstack(rows), np.concatenate(errs)
            dq = np.linalg.solve(jac.T @ jac + w.damping * np.eye(model.nv), jac.T @ err)
            q = np.clip(pin.integrate(model, q, dq), self._lo, self._hi)
            if np.linalg.norm(dq) < w.tolerance:
                break
        return q, it
