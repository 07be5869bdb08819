"""Reads a :class:`RobotState` out of ``MjData`` (a perfect state estimator)."""

from __future__ import annotations

import mujoco
import numpy as np

from gaitstack.types import RobotState
from gaitstack.world.builder import World


class StateReader:
    """Precomputes index arrays so that one read is a handful of numpy gathers."""

    def __init__(self, world: World) -> None:
        idx = world.indices
        self._idx = idx
        self._base_q = slice(idx.base_qpos, idx.base_qpos + 7)
        self._base_v = slice(idx.base_dof, idx.base_dof + 6)
        self._foot_geoms = idx.foot_geoms

    def read(self, data: mujoco.MjData) -> RobotState:
        idx = self._idx
        base_q = data.qpos[self._base_q]
        base_v = data.qvel[self._base_v]
        ncon = data.ncon
        if ncon:
            touching = data.contact.geom[:ncon].ravel()
            contact = np.isin(self._foot_geoms, touching)  # (n_feet,)
        else:
            contact = np.zeros(len(self._foot_geoms), dtype=bool)
        return RobotState(
            t=float(data.time),
            base_pos=base_q[:3].copy(),
            base_quat=base_q[3:7].copy(),
            base_lin_vel=base_v[:3].copy(),  # free joint: linear velocity in world
            base_ang_vel=base_v[3:6].copy(),  # free joint: angular velocity in body frame
            q=data.qpos[idx.joint_qpos],
            qd=data.qvel[idx.joint_dof],
            tau=data.actuator_force[idx.actuators],
            foot_pos=data.site_xpos[idx.foot_sites],  # (n_feet, 3)
            foot_contact=contact,
        )
