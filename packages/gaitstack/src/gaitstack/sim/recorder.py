"""Records every signal of a run at control rate into preallocated arrays."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gaitstack.sim.state_reader import StateLayout, state_layout
from gaitstack.types import JointCommand, RobotState, VelocityCommand, quat_to_rpy


@dataclass
class Recording:
    """Time series of one run, T ticks at control rate.

    Arrays: ``t`` (T,) [s]; ``base_pos`` (T, 3) [m]; ``base_quat`` (T, 4) (w, x, y, z);
    ``rpy`` (T, 3) [rad]; ``base_lin_vel`` (T, 3) world [m/s]; ``heading_vel`` (T, 3) yaw frame [m/s];
    ``base_ang_vel`` (T, 3) body [rad/s]; ``yaw_rate`` (T,) [rad/s]; ``q``, ``qd``, ``tau``,
    ``q_ref``, ``tau_ff`` (T, n); ``command`` (T, 3) (vx, vy, yaw_rate); ``foot_pos`` (T, n_feet, 3);
    ``foot_contact`` (T, n_feet) bool; ``terrain_contact`` (T, n_terrain) bool (a robot geom touches
    terrain feature i, manifest order); ``extra`` controller signals by name, (T, ...) each.
    """

    joint_names: tuple[str, ...]
    foot_names: tuple[str, ...]
    arrays: dict[str, np.ndarray]
    n: int = 0
    extra: dict[str, list[Any]] = field(default_factory=dict)

    def __getattr__(self, name: str) -> np.ndarray:
        arrays = self.__dict__.get("arrays", {})
        if name in arrays:
            return arrays[name][: self.__dict__["n"]]
        raise AttributeError(name)

    def save(self, path: Path) -> None:
        """Write ``timeseries.npz``: every array, plus joint and foot names (no pickles)."""
        payload: dict[str, Any] = {k: v[: self.n] for k, v in self.arrays.items()}
        for key, values in self.extra.items():
            try:
                payload[f"extra/{key}"] = np.asarray(values, dtype=float)
            except (TypeError, ValueError):
                continue
        payload["joint_names"] = np.array(self.joint_names, dtype=str)
        payload["foot_names"] = np.array(self.foot_names, dtype=str)
        np.savez_compressed(path, **payload)


class Recorder:
    """Records each tick into preallocated arrays: the state reader's whole row (one copy, see
    :mod:`gaitstack.sim.state_reader`), the contacts, the command and the joint command; the named
    series are column views of the rows, made once in :meth:`finish`."""

    def __init__(
        self,
        capacity: int,
        joint_names: tuple[str, ...],
        foot_names: tuple[str, ...],
        n_terrain: int = 0,
        layout: StateLayout | None = None,
    ) -> None:
        n, f = len(joint_names), len(foot_names)
        self.layout = layout or state_layout(n, f)
        self.rows = np.zeros((capacity, self.layout.length))  # (T, L)
        self.q_ref = np.zeros((capacity, n))
        self.tau_ff = np.zeros((capacity, n))
        self.command = np.zeros((capacity, 3))
        self.foot_contact = np.zeros((capacity, f), dtype=bool)
        self.terrain_contact = np.zeros((capacity, n_terrain), dtype=bool)
        self.recording = Recording(joint_names, foot_names, {})

    def record(
        self, row: np.ndarray, state: RobotState, command: VelocityCommand, joint: JointCommand, extra: dict[str, Any]
    ) -> None:
        """Tick ``recording.n``: ``row`` is the reader's row that ``state`` views (``StateReader.row``)."""
        rec = self.recording
        k = rec.n
        self.rows[k] = row
        self.foot_contact[k] = state.foot_contact
        if self.terrain_contact.shape[1]:
            self.terrain_contact[k] = state.terrain_contact
        self.command[k] = (command.vx, command.vy, command.yaw_rate)
        self.q_ref[k] = joint.q
        self.tau_ff[k] = joint.tau_ff
        for key, value in extra.items():
            rec.extra.setdefault(key, []).append(value)
        rec.n = k + 1

    def finish(self) -> Recording:
        """Name the columns and derive the frame-dependent series once, after the run (not in the loop)."""
        rec = self.recording
        n = rec.n
        fields = self.layout.fields
        a = {name: self.rows[:, where] for name, where in fields.items()}
        a["t"] = a["t"][:, 0]
        a["foot_pos"] = a["foot_pos"].reshape(len(self.rows), self.layout.n_feet, 3)
        a.update(
            q_ref=self.q_ref,
            tau_ff=self.tau_ff,
            command=self.command,
            foot_contact=self.foot_contact,
            terrain_contact=self.terrain_contact,
        )
        rec.arrays = a
        quat = a["base_quat"][:n]
        rpy = quat_to_rpy(quat) if n else np.zeros((0, 3))
        yaw = rpy[:, 2]
        c, s = np.cos(yaw), np.sin(yaw)
        v = a["base_lin_vel"][:n]
        heading = np.stack([c * v[:, 0] + s * v[:, 1], -s * v[:, 0] + c * v[:, 1], v[:, 2]], axis=-1)
        # yaw rate = world-z component of R(q) omega_body = (R[2, :] . omega)
        w, x, y, z = quat.T
        r20, r21, r22 = 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)
        omega = a["base_ang_vel"][:n]
        yaw_rate = r20 * omega[:, 0] + r21 * omega[:, 1] + r22 * omega[:, 2]
        a["rpy"], a["heading_vel"], a["yaw_rate"] = rpy, heading, yaw_rate
        return rec
