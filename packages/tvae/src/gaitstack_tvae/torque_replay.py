"""Lifted trajectories replayed on the robot in MuJoCo: the planned torques plus a joint PD.

From the trajectory's first frame (the base's pose and velocity, the joints' angles and rates), every
physics step applies

    tau = tau_plan(k) + kp (q_plan(t) - q) - kd qdot      (clipped to the robot's torque limits)

with tau_plan held over each 20 ms frame and q_plan interpolated between frames (kp 80 N m/rad, kd 2
N m s/rad: shared/notes/tvae.md). The run falls when the base drops below or tilts past robot.toml's fall
thresholds. A 2D plan says nothing about the robot's roll, yaw and sideways motion: the PD holds them.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from gaitstack import RobotDescription, build_world, get_registry


@dataclass(frozen=True)
class ReplayResult:
    fell: bool
    fall_time: float  # [s] NaN if it did not fall
    vx_mean: float  # [m/s] the base's mean forward speed
    vx_plan: float  # [m/s] the plan's
    height_error: float  # [m] mean |base z - plan|


class TorqueReplay:
    def __init__(self, robot: RobotDescription, kp: float = 80.0, kd: float = 2.0, physics_dt: float = 0.002) -> None:
        flat = get_registry().get("terrains", "flat")
        self.world = build_world(robot, [("flat", flat.factory(flat.params()))], physics_dt=physics_dt)
        self.robot, self.kp, self.kd, self.dt = robot, kp, kd, physics_dt
        self.model = self.world.model
        self.data = mujoco.MjData(self.model)
        self.limits = robot.torque_limits
        self.fall = robot.config.fall

    def run(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray, base: np.ndarray, frame_dt: float) -> ReplayResult:
        """One trajectory's frames: q, qd, tau (H, J), base (H, 6) (x, z, pitch, xdot, zdot, pitch rate);
        the PD tracks the planned joint angles."""
        return self._run(q, qd, tau, base, frame_dt, None)

    def run_law(
        self, q: np.ndarray, qd: np.ndarray, tau_policy: np.ndarray, base: np.ndarray, frame_dt: float, pose: np.ndarray
    ) -> ReplayResult:
        """The policy's torque law instead: ``tau_policy + kp (pose - q) - kd qdot``, the PD toward a fixed pose
        (what a decoder that reproduced its targets exactly would do)."""
        return self._run(q, qd, tau_policy, base, frame_dt, pose)

    def _run(self, q, qd, tau, base, frame_dt, pose) -> ReplayResult:
        m, d, ix = self.model, self.data, self.world.indices
        mujoco.mj_resetData(m, d)
        d.qpos[ix.base_qpos : ix.base_qpos + 3] = (base[0, 0], 0.0, base[0, 1])
        half = 0.5 * base[0, 2]
        d.qpos[ix.base_qpos + 3 : ix.base_qpos + 7] = (np.cos(half), 0.0, np.sin(half), 0.0)
        d.qvel[ix.base_dof : ix.base_dof + 3] = (base[0, 3], 0.0, base[0, 4])
        d.qvel[ix.base_dof + 3 : ix.base_dof + 6] = (0.0, base[0, 5], 0.0)  # body frame: pitch only
        d.qpos[ix.joint_qpos] = q[0]
        d.qvel[ix.joint_dof] = qd[0]
        mujoco.mj_forward(m, d)
        frames = len(q)
        steps = int(round(frames * frame_dt / self.dt))
        xs, zs = [], []
        for step in range(steps):
            t = step * self.dt
            k = min(int(t / frame_dt), frames - 1)
            w = t / frame_dt - k
            if pose is not None:
                target = pose
            else:
                target = q[k] if k + 1 >= frames else (1 - w) * q[k] + w * q[k + 1]
            torque = tau[k] + self.kp * (target - d.qpos[ix.joint_qpos]) - self.kd * d.qvel[ix.joint_dof]
            d.ctrl[ix.actuators] = np.clip(torque, -self.limits, self.limits)
            mujoco.mj_step(m, d)
            height = d.qpos[ix.base_qpos + 2]
            up = d.xmat[ix.base_body][8]  # body z . world z
            xs.append(d.qpos[ix.base_qpos])
            zs.append(height)
            if height < self.fall.min_base_height or up < np.cos(self.fall.max_tilt):
                return ReplayResult(True, t, float("nan"), float(np.mean(base[:, 3])), float("nan"))
        duration = steps * self.dt
        z_plan = np.interp(np.arange(steps) * self.dt, frame_dt * np.arange(frames), base[:, 1])
        return ReplayResult(
            False,
            float("nan"),
            float((xs[-1] - base[0, 0]) / duration),
            float(np.mean(base[:, 3])),
            float(np.mean(np.abs(np.array(zs) - z_plan))),
        )
