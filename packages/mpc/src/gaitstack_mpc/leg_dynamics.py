"""Whole-body quantities the leg controllers need, from Pinocchio, once per control tick.

For every foot i (a site in the MJCF, an operational frame in Pinocchio), in world-aligned axes:

* ``jacobian[i]`` (3, nv): linear foot Jacobian; its leg block J_i (3, 3) maps leg joint rates to
  foot velocity.
* ``jdot_qdot[i]`` (3,): J_i-dot q-dot, the foot's classical acceleration at zero joint acceleration.
* ``op_inertia[i]`` (3, 3): Lambda_i = (J_i M_ii^-1 J_i^T)^-1, the foot's operational-space inertia
  with M_ii the leg's own block of the joint-space inertia: the swing leg is driven against a body
  that the stance legs hold, so the base's own motion is not credited to the swing foot.
* ``bias`` (nv,): C(q, q-dot) q-dot + G(q), Pinocchio's nonlinear effects.

MuJoCo's free joint velocity is (v_world, w_body); Pinocchio's is (v_body, w_body): converted here.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from gaitstack import RobotDescription, RobotState, build_pinocchio_model, mujoco_to_pinocchio_q, quat_to_matrix


class LegDynamics:
    def __init__(self, robot: RobotDescription) -> None:
        self.model = build_pinocchio_model(robot)
        self.data = self.model.createData()
        self.mass = float(pin.computeTotalMass(self.model))
        names = list(self.model.names)[1:]
        if self.model.joints[1].shortname() != "JointModelFreeFlyer":
            raise ValueError("the robot's first joint must be a free joint")
        # pinocchio v index of each robot.toml joint; robot.toml order may differ from the tree's
        self._v_of_joint = np.array([self.model.joints[names.index(j) + 1].idx_v for j in robot.joint_names])
        self._q_of_joint = np.array([self.model.joints[names.index(j) + 1].idx_q for j in robot.joint_names])
        self.frames = [self.model.getFrameId(s) for s in robot.foot_sites]
        self.n_feet = len(self.frames)
        groups = list(robot.config.joint_groups.values())
        if len(groups) != self.n_feet or any(len(g) != 3 for g in groups):
            raise ValueError("convex-mpc needs one 3-joint group per foot (a 12-DoF quadruped)")
        self.leg_joints = [robot.group_indices(g) for g in robot.config.joint_groups]  # indices into q (n,)
        self.leg_v = [self._v_of_joint[idx] for idx in self.leg_joints]
        self.jacobian = np.zeros((self.n_feet, 3, self.model.nv))
        self.jdot_qdot = np.zeros((self.n_feet, 3))
        self.op_inertia = np.zeros((self.n_feet, 3, 3))
        self.foot_vel = np.zeros((self.n_feet, 3))
        self.bias = np.zeros(self.model.nv)

    def configuration(self, state: RobotState) -> tuple[np.ndarray, np.ndarray]:
        """Pinocchio (q, v) of a RobotState."""
        q = np.zeros(self.model.nq)
        q[:7] = mujoco_to_pinocchio_q(np.concatenate([state.base_pos, state.base_quat]))
        q[self._q_of_joint] = state.q
        v = np.zeros(self.model.nv)
        v[:3] = quat_to_matrix(state.base_quat).T @ state.base_lin_vel
        v[3:6] = state.base_ang_vel
        v[self._v_of_joint] = state.qd
        return q, v

    def update(self, state: RobotState, swing: np.ndarray) -> None:
        """Recompute everything at ``state``; operational inertias only for legs in ``swing`` (n_feet,)."""
        model, data = self.model, self.data
        q, v = self.configuration(state)
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        self.bias = pin.nonLinearEffects(model, data, q, v)
        mass_matrix = None
        if swing.any():
            pin.crba(model, data, q)
            mass_matrix = np.triu(data.M) + np.triu(data.M, 1).T
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        for i, fid in enumerate(self.frames):
            jac = pin.getFrameJacobian(model, data, fid, frame)[:3]  # (3, nv)
            self.jacobian[i] = jac
            self.foot_vel[i] = jac @ v
            self.jdot_qdot[i] = pin.getFrameClassicalAcceleration(model, data, fid, frame).linear
            if swing[i] and mass_matrix is not None:
                legv = self.leg_v[i]
                j_leg = jac[:, legv]  # (3, 3)
                m_leg = mass_matrix[np.ix_(legv, legv)]  # (3, 3)
                self.op_inertia[i] = np.linalg.inv(j_leg @ np.linalg.solve(m_leg, j_leg.T))

    def leg_jacobian(self, i: int) -> np.ndarray:
        """J_i (3, 3): foot velocity per leg-joint rate, world-aligned."""
        return self.jacobian[i][:, self.leg_v[i]]

    def centroidal_inertia(self, state: RobotState) -> np.ndarray:
        """Composite rigid-body rotational inertia about the CoM, in the base frame (3, 3) [kg m^2]."""
        q, _ = self.configuration(state)
        pin.ccrba(self.model, self.data, q, np.zeros(self.model.nv))
        inertia_world = self.data.Ig.inertia  # world-aligned, about the CoM
        rot = quat_to_matrix(state.base_quat)
        return rot.T @ inertia_world @ rot
