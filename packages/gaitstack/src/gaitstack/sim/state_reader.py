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
        self._n_feet = len(idx.foot_geoms)
        # geom id -> foot index (or -1): a table lookup is ~5x faster than np.isin per tick
        self._foot_of_geom = np.full(world.model.ngeom + 1, -1, dtype=np.intp)
        self._foot_of_geom[idx.foot_geoms] = np.arange(self._n_feet)
        self._n_terrain = len(world.terrains)
        owner = world.terrain_of_geom if world.terrain_of_geom is not None else np.full(world.model.ngeom, -1)
        self._terrain_of_geom = np.append(owner, -1)  # (ngeom + 1,)
        self._is_robot = np.zeros(world.model.ngeom + 1, dtype=bool)
        self._is_robot[idx.robot_geoms] = True
        self._foot_list = self._foot_of_geom.tolist()
        self._terrain_list = self._terrain_of_geom.tolist()
        self._robot_list = self._is_robot.tolist()

    def read(self, data: mujoco.MjData) -> RobotState:
        idx = self._idx
        qpos, qvel = data.qpos.copy(), data.qvel.copy()  # one copy each; the fields below are views of them
        base_q = qpos[self._base_q]
        base_v = qvel[self._base_v]
        contact = np.zeros(self._n_feet, dtype=bool)  # (n_feet,)
        terrain = np.zeros(self._n_terrain, dtype=bool)  # (n_terrain,)
        ncon = data.ncon
        if ncon:
            # a plain loop: a legged robot has a handful of contacts, where numpy's per-call cost dominates
            foot_of, terrain_of, is_robot = self._foot_list, self._terrain_list, self._robot_list
            for g1, g2 in data.contact.geom[:ncon].tolist():
                f = foot_of[g1]
                if f >= 0:
                    contact[f] = True
                f = foot_of[g2]
                if f >= 0:
                    contact[f] = True
                if is_robot[g1] and terrain_of[g2] >= 0:
                    terrain[terrain_of[g2]] = True
                elif is_robot[g2] and terrain_of[g1] >= 0:
                    terrain[terrain_of[g1]] = True
        return RobotState(
            t=float(data.time),
            base_pos=base_q[:3],
            base_quat=base_q[3:7],
            base_lin_vel=base_v[:3],  # free joint: linear velocity in world
            base_ang_vel=base_v[3:6],  # free joint: angular velocity in body frame
            q=qpos[idx.joint_qpos],
            qd=qvel[idx.joint_dof],
            tau=data.actuator_force[idx.actuators],
            foot_pos=data.site_xpos[idx.foot_sites],  # (n_feet, 3)
            foot_contact=contact,
            terrain_contact=terrain,
        )
