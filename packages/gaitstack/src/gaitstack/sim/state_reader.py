"""Reads a :class:`RobotState` out of ``MjData`` (a perfect state estimator), into preallocated rows.

One read fills one flat row (L,) float64 with four gathers from MjData and sets the time::

    row = [ t | base_pos (3), base_quat (4), q (n)          <- qpos
              | base_lin_vel (3), base_ang_vel (3), qd (n)  <- qvel
              | tau (n)                                     <- actuator_force
              | foot_pos (n_feet * 3) ]                     <- site_xpos

and the :class:`RobotState` it returns is made of views of that row (built once, not per tick). The
run loop records the row as it is (:class:`~gaitstack.sim.recorder.Recorder`), so a tick costs a few
microseconds of Python, not the dozens that building a dozen arrays and a dataclass per tick did.

The reader keeps two such rows and fills them in turn: a state stays valid through the next read
(a controller may compare this tick's state with the last), and is overwritten by the one after.
A component that keeps a state's arrays longer copies them (``state.q.copy()``), as the built-in
ones do.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from gaitstack.types import RobotState
from gaitstack.world.builder import World


@dataclass(frozen=True)
class StateLayout:
    """Where each recorded :class:`RobotState` field lies in a reader's row: ``fields[name]`` is a
    slice of the row (``foot_pos`` flattened, (n_feet * 3,)); ``length`` is L."""

    fields: dict[str, slice]
    length: int
    n_feet: int


def state_layout(n_joints: int, n_feet: int) -> StateLayout:
    """The row layout for a robot of ``n_joints`` actuated joints and ``n_feet`` feet."""
    sizes = [
        ("t", 1),
        ("base_pos", 3),
        ("base_quat", 4),
        ("q", n_joints),
        ("base_lin_vel", 3),
        ("base_ang_vel", 3),
        ("qd", n_joints),
        ("tau", n_joints),
        ("foot_pos", 3 * n_feet),
    ]
    fields, start = {}, 0
    for name, size in sizes:
        fields[name] = slice(start, start + size)
        start += size
    return StateLayout(fields, start, n_feet)


class _Slot:
    """One preallocated row and the RobotState of views into it."""

    def __init__(self, layout: StateLayout, n_terrain: int) -> None:
        f = layout.fields
        self.row = np.zeros(layout.length)
        self.foot_contact = np.zeros(layout.n_feet, dtype=bool)
        self.terrain_contact = np.zeros(n_terrain, dtype=bool)
        row = self.row
        self.state = RobotState(
            t=0.0,
            base_pos=row[f["base_pos"]],
            base_quat=row[f["base_quat"]],
            base_lin_vel=row[f["base_lin_vel"]],  # free joint: linear velocity in world
            base_ang_vel=row[f["base_ang_vel"]],  # free joint: angular velocity in body frame
            q=row[f["q"]],
            qd=row[f["qd"]],
            tau=row[f["tau"]],
            foot_pos=row[f["foot_pos"]].reshape(layout.n_feet, 3),  # a view: the row is contiguous
            foot_contact=self.foot_contact,
            terrain_contact=self.terrain_contact,
        )
        # the four gathers' destinations (contiguous views of the row)
        self.from_qpos = row[f["base_pos"].start : f["q"].stop]
        self.from_qvel = row[f["base_lin_vel"].start : f["qd"].stop]
        self.from_force = row[f["tau"]]
        self.from_sites = row[f["foot_pos"]]


class _DataViews:
    """Views of one MjData's arrays. MjData allocates its buffers once, so a view taken at the start
    stays valid for the life of the data, and reading it skips the attribute lookups per tick."""

    def __init__(self, data: mujoco.MjData) -> None:
        self.data = data
        self.qpos, self.qvel = data.qpos, data.qvel
        self.actuator_force = data.actuator_force
        self.site_xpos = data.site_xpos.reshape(-1)  # (nsite * 3,)


class StateReader:
    """``read(data)``: the robot's state at ``data``'s time, as views of a preallocated row (module
    docstring). Precomputes the gather indices, so that a read is four ``take`` calls and the
    contact scan (measured: faster than one ``mj_getState`` and a gather from its output)."""

    def __init__(self, world: World) -> None:
        idx = world.indices
        n, n_feet = len(idx.joint_qpos), len(idx.foot_sites)
        self.layout = state_layout(n, n_feet)
        base_q = np.arange(idx.base_qpos, idx.base_qpos + 7)
        base_v = np.arange(idx.base_dof, idx.base_dof + 6)
        self._qpos_index = np.concatenate([base_q, idx.joint_qpos]).astype(np.intp)  # (7 + n,)
        self._qvel_index = np.concatenate([base_v, idx.joint_dof]).astype(np.intp)  # (6 + n,)
        self._force_index = np.asarray(idx.actuators, dtype=np.intp)  # (n,)
        self._site_index = (3 * np.asarray(idx.foot_sites)[:, None] + np.arange(3)).reshape(-1).astype(np.intp)
        # geom id -> foot index (or -1), -> terrain feature (or -1), is a robot geom: Python lists,
        # since a legged robot has a handful of contacts, where numpy's per-call cost dominates. One
        # entry more than ngeom: a contact's geom -1 (a flex) reads that last, neutral entry.
        ngeom = world.model.ngeom
        foot_of_geom = np.full(ngeom + 1, -1, dtype=np.intp)
        foot_of_geom[idx.foot_geoms] = np.arange(len(idx.foot_geoms))
        owner = world.terrain_of_geom if world.terrain_of_geom is not None else np.full(ngeom, -1)
        is_robot = np.zeros(ngeom + 1, dtype=bool)
        is_robot[idx.robot_geoms] = True
        self._foot_list = foot_of_geom.tolist()
        self._terrain_list = np.append(owner, -1).tolist()
        self._robot_list = is_robot.tolist()
        self._slots = (_Slot(self.layout, len(world.terrains)), _Slot(self.layout, len(world.terrains)))
        self._next = 0
        self._views: _DataViews | None = None

    @property
    def row(self) -> np.ndarray:
        """The row (L,) of the last read (its layout: :attr:`layout`)."""
        return self._slots[self._next ^ 1].row

    def read(self, data: mujoco.MjData) -> RobotState:
        views = self._views
        if views is None or views.data is not data:
            views = self._views = _DataViews(data)
        slot = self._slots[self._next]
        self._next ^= 1
        # mode="clip": the indices are valid, and "raise" would buffer the output
        views.qpos.take(self._qpos_index, out=slot.from_qpos, mode="clip")
        views.qvel.take(self._qvel_index, out=slot.from_qvel, mode="clip")
        views.actuator_force.take(self._force_index, out=slot.from_force, mode="clip")
        views.site_xpos.take(self._site_index, out=slot.from_sites, mode="clip")
        t = data.time
        slot.row[0] = t
        contact, terrain = slot.foot_contact, slot.terrain_contact
        contact.fill(False)  # (fill: a third of a slice assignment's cost)
        terrain.fill(False)
        if data.ncon:
            foot_of, terrain_of, is_robot = self._foot_list, self._terrain_list, self._robot_list
            for g1, g2 in data.contact.geom.tolist():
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
        state = slot.state
        object.__setattr__(state, "t", t)  # RobotState is frozen for its users; the reader owns this one
        return state
