"""Keypoint inverse kinematics with Pinocchio: damped least squares with joint limits.

Per frame, from the seed configuration q0 (the joint-space mapping: a cold start lands on wrong arm
solutions), iterate

    e   = [w_p (p*_i - p_i(q)) ..., w_R log(R*_pelvis R_pelvis(q)^T), w_reg (q0 - q)_joints]
    dq  = (J^T J + lambda I)^-1 J^T e
    q  <- clamp(integrate(q, dq), joint limits)

with J the matching stack of world-aligned frame Jacobians. Joint limits are hard: every iterate is
projected onto them (so the result never violates a limit). With a floor, each foot-box corner c_j
(in its sole frame) adds a smooth one-sided residual on its depth below the floor
``z_f(x) = z0 + g (x - x0)``:

    r_j = R_sole c_j,  p_j = p_sole + r_j,  d_j = z_f(p_j,x) - p_j,z
    e_j = w_f s softplus(d_j / s),   row: w_f sigmoid(d_j / s) (J_z + r_y J_wx - r_x J_wy - g (J_x + r_z J_wy - r_y J_wz))

(the point Jacobian of ``p_j`` from the sole frame's linear and angular Jacobian rows; s the
softness, 1 mm). It is ~d_j deep below, ~0 well above, and smooth in between: a hard active set
(rows only for corners below) chatters, because a corner pushed up loses its row and the weak
regularisation pulls the free ankle straight back in one Gauss-Newton step. The steps are limited
(``max_step`` per coordinate, the step scaled down as a whole) for the same reason: a full
Gauss-Newton step on a joint that only the regularisation holds jumps past the floor's reach. The iterate ends
when the step the limits let through (not ``dq``, which stays large while a limit holds a joint) is below
``tolerance``; where the floor's stiff penalty and a limit make it cycle (the cost not lower for
``stall_iterations`` iterates) or at the cap, it returns the lowest-cost iterate. Pinocchio does the kinematics; the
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
    tolerance: float = 1e-3  # [rad or m] step norm that ends the iterate (1e-5 took twice the iterations for 0.01 mm)
    floor: float = 200.0  # weight of a foot-box corner below the floor
    max_step: float = 0.1  # [rad or m] largest change of one coordinate per iterate
    stall_iterations: int = 3  # iterates in a row without a lower cost that end the solve (best iterate kept)
    floor_softness: float = 0.001  # [m] length scale of the floor's one-sided penalty


@dataclass(frozen=True)
class Floor:
    """The floor the feet must stay above: ``z(x) = z0 + grade (x - x0)`` [m], and the foot-box
    corners (frame id, (c, 3) points in that frame [m]) that it holds up."""

    z0: float
    grade: float
    x0: float
    corners: tuple[tuple[int, np.ndarray], ...]

    def height(self, x: np.ndarray) -> np.ndarray:
        return self.z0 + self.grade * (x - self.x0)


class KeypointIK:
    def __init__(
        self,
        kin: RobotKinematics,
        frames: list[str],
        foot_frames: list[str],
        root_frame: str,
        weights: IKWeights | None = None,
        frame_weights: dict[str, float] | None = None,
        joint_regularization: dict[str, float] | None = None,
    ) -> None:
        """``frame_weights`` {frame: weight} replaces the position weight of those frames (guide
        points such as knees and elbows, weighted below the end points they help to reach);
        ``joint_regularization`` {joint: weight} replaces ``regularization`` for those joints (a torso
        held near the source's, instead of twisting to bring the hands onto their targets)."""
        self.kin = kin
        self.frames = [kin.frame_id(f) for f in frames]
        self.foot = {kin.frame_id(f) for f in foot_frames}
        self.root = kin.frame_id(root_frame)
        self.w = weights or IKWeights()
        self.frame_weight = {kin.frame_id(f): w for f, w in (frame_weights or {}).items()}
        # per joint (robot.toml order): the regularisation weight toward the seed, w_reg unless named
        self.reg_weight = np.full(len(kin.q_index), self.w.regularization)
        for name, weight in (joint_regularization or {}).items():
            self.reg_weight[kin.robot.joint_names.index(name)] = weight
        self._reg_rows = np.zeros((len(kin.v_index), kin.model.nv))  # the same every iterate: built once
        self._reg_rows[np.arange(len(kin.v_index)), kin.v_index] = self.reg_weight
        nq = kin.model.nq
        self._lo = np.full(nq, -np.inf)
        self._hi = np.full(nq, np.inf)
        self._lo[kin.q_index], self._hi[kin.q_index] = kin.limits[:, 0], kin.limits[:, 1]
        self._eye = np.eye(kin.model.nv)

    def solve(
        self,
        q0: np.ndarray,
        targets: np.ndarray,
        root_rot: np.ndarray | None,
        foot_rot: dict[int, np.ndarray] | None = None,
        floor: Floor | None = None,
        start: np.ndarray | None = None,
    ) -> tuple[np.ndarray, int]:
        """Configuration matching ``targets`` (k, 3) [m] for the frames, seeded by ``q0``; returns it
        and the iterations used. ``root_rot`` (3, 3) targets the root frame's orientation;
        ``foot_rot`` {frame id: (3, 3)} optional foot orientations (flat feet in stance); ``floor``
        keeps the foot boxes' corners above it; ``start`` (nq,) is where the iterate begins (the
        previous frame's solution: a warm start), q0 by default, which stays the regularisation's
        target either way."""
        model, data, w = self.kin.model, self.kin.data, self.w
        q = np.clip((q0 if start is None else start).copy(), self._lo, self._hi)
        frame_ref = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        it = 0
        damping = w.damping * self._eye
        best_cost, best_q, stalled = np.inf, q, 0  # the lowest-cost iterate, returned if the iterate cycles
        orientations = [(self.root, root_rot)] if root_rot is not None else []
        orientations += list((foot_rot or {}).items())
        frames = set(self.frames) | {fid for fid, _ in orientations}  # every frame a row needs, once
        frames |= {fid for fid, _ in floor.corners} if floor is not None else set()
        for it in range(1, w.iterations + 1):  # noqa: B007 (the count is reported after the loop)
            pin.computeJointJacobians(model, data, q)  # forward kinematics included
            pin.updateFramePlacements(model, data)
            jacobian = {fid: pin.getFrameJacobian(model, data, fid, frame_ref) for fid in frames}  # (6, nv) each
            rows, errs = [], []
            for fid, target in zip(self.frames, targets):
                weight = self.frame_weight.get(fid, w.feet if fid in self.foot else w.position)
                rows.append(weight * jacobian[fid][:3])
                errs.append(weight * (target - data.oMf[fid].translation))
            for fid, rot in orientations:
                rows.append(w.orientation * jacobian[fid][3:])
                errs.append(w.orientation * pin.log3(rot @ data.oMf[fid].rotation.T))
            if floor is not None:
                for fid, corners in floor.corners:
                    placement = data.oMf[fid]
                    r = corners @ placement.rotation.T  # (c, 3) world offsets of the corners
                    p = placement.translation + r
                    x = (floor.height(p[:, 0]) - p[:, 2]) / w.floor_softness  # (c,) depth below, in softness units
                    near = np.flatnonzero(x > -8.0)  # further above, the penalty and its slope are ~0
                    if near.size == 0:
                        continue
                    jac6 = jacobian[fid]
                    rb = r[near]
                    jz = jac6[2] + rb[:, 1:2] * jac6[3] - rb[:, 0:1] * jac6[4]
                    jx = jac6[0] + rb[:, 2:3] * jac6[4] - rb[:, 1:2] * jac6[5]
                    slope = 1.0 / (1.0 + np.exp(-x[near]))  # d softplus / d depth
                    rows.append(w.floor * slope[:, None] * (jz - floor.grade * jx))
                    errs.append(w.floor * w.floor_softness * np.logaddexp(0.0, x[near]))
            rows.append(self._reg_rows)
            errs.append(self.reg_weight * (q0[self.kin.q_index] - q[self.kin.q_index]))
            jac, err = np.vstack(rows), np.concatenate(errs)
            cost = float(err @ err)
            if cost < best_cost * (1.0 - 1e-6):
                best_cost, best_q, stalled = cost, q, 0
            else:
                stalled += 1
                if stalled >= w.stall_iterations:  # a limit cycle: the floor's stiff penalty against a limit
                    return best_q, it
            dq = np.linalg.solve(jac.T @ jac + damping, jac.T @ err)
            dq *= min(1.0, w.max_step / max(float(np.abs(dq).max()), 1e-12))  # a trust region
            moved = np.clip(pin.integrate(model, q, dq), self._lo, self._hi)
            step = pin.difference(model, q, moved)  # the step the limits let through
            q = moved
            if np.linalg.norm(step) < w.tolerance:  # dq itself stays large where a limit holds a joint
                return q, it
        return best_q, it  # the iteration cap: the best iterate seen
