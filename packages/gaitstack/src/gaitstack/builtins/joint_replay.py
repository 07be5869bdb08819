"""``joint-replay``: play a joint trajectory file under joint PD.

File formats (joint names need not cover every joint; the others hold ``hold_pose``):

* ``.npz`` with ``joint_names`` (n,) str, ``q`` (T, n) [rad], and ``fps`` [1/s] or ``t`` (T,) [s];
  optional ``qd`` (T, n) [rad/s] (else finite differences). Loaded with ``allow_pickle=False``.
* ``.csv`` with a header ``t,<joint>,<joint>,...`` and one row per sample.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pydantic import Field, field_validator

from gaitstack.controller import ControlContext, Controller
from gaitstack.errors import GaitstackError
from gaitstack.specs import Params
from gaitstack.types import JointCommand, RobotState, VelocityCommand


class JointReplayParams(Params):
    file: str = Field(..., description="trajectory file (.npz or .csv), relative to the working directory")
    loop: bool = Field(False, description="restart at the end instead of holding the last sample")
    speed: float = Field(1.0, gt=0, description="playback speed factor [-]")
    start_delay: float = Field(0.0, ge=0, description="hold the first sample this long first [s]")
    hold_pose: str = Field("stand", description="robot.toml pose for joints the file does not name")
    kp_scale: float = Field(1.0, gt=0, description="multiplies robot.toml pd.kp [-]")
    kd_scale: float = Field(1.0, ge=0, description="multiplies robot.toml pd.kd [-]")

    @field_validator("file")
    @classmethod
    def _exists(cls, value: str) -> str:
        path = Path(value)
        if not path.is_file():
            raise ValueError(f"trajectory file '{value}' does not exist (from {Path.cwd()})")
        if path.suffix not in (".npz", ".csv"):
            raise ValueError(f"trajectory file '{value}' must be .npz or .csv")
        return value


def load_trajectory(path: Path) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """``(joint_names, t (T,) [s], q (T, n) [rad])`` from a .npz or .csv trajectory file."""
    if path.suffix == ".npz":
        with np.load(path, allow_pickle=False) as f:
            for key in ("joint_names", "q"):
                if key not in f:
                    raise GaitstackError(
                        f"trajectory file has no '{key}' array", where=str(path), choices=f.files, got=key
                    )
            names = tuple(str(n) for n in f["joint_names"])
            q = np.asarray(f["q"], dtype=float)
            if "t" in f:
                t = np.asarray(f["t"], dtype=float)
            elif "fps" in f:
                t = np.arange(len(q)) / float(f["fps"])
            else:
                raise GaitstackError("trajectory file needs 't' or 'fps'", where=str(path))
    else:
        header = path.read_text().splitlines()[0].split(",")
        if header[0].strip() != "t":
            raise GaitstackError("CSV trajectory must start with a 't' column", where=str(path))
        table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        names, t, q = tuple(h.strip() for h in header[1:]), table[:, 0], table[:, 1:]
    if q.ndim != 2 or q.shape != (len(t), len(names)) or len(t) < 2:
        raise GaitstackError(
            f"trajectory has q of shape {q.shape} for {len(names)} joints and {len(t)} times", where=str(path)
        )
    if np.any(np.diff(t) <= 0):
        raise GaitstackError("trajectory times must increase strictly", where=str(path))
    return names, t, q


class JointReplay(Controller):
    """Linear interpolation of the file's samples; ``qd`` reference by finite differences."""

    def __init__(self, params: JointReplayParams) -> None:
        self.params = params
        self._names, self._t, self._q = load_trajectory(Path(params.file))

    def reset(self, context: ControlContext, state: RobotState) -> None:
        robot = context.robot
        unknown = [n for n in self._names if n not in robot.joint_names]
        if unknown:
            raise GaitstackError(
                f"trajectory names joints the robot does not have: {unknown}",
                where="controller.params.file",
                choices=robot.joint_names,
                got=unknown[0],
            )
        self._columns = np.array([robot.joint_names.index(n) for n in self._names])
        self._hold = robot.pose(self.params.hold_pose)
        self._qd = np.gradient(self._q, self._t, axis=0)  # (T, k)
        self._kp = robot.kp * self.params.kp_scale
        self._kd = robot.kd * self.params.kd_scale
        self._t0 = state.t
        self._zeros = np.zeros(robot.n_joints)
        self.samples_played = 0

    def _clip_time(self, t: float) -> float:
        duration = self._t[-1] - self._t[0]
        tau = (t - self._t0 - self.params.start_delay) * self.params.speed
        if self.params.loop:
            return self._t[0] + (max(tau, 0.0) % duration)
        return self._t[0] + min(max(tau, 0.0), duration)

    def compute(self, state: RobotState, command: VelocityCommand) -> JointCommand:
        s = self._clip_time(state.t)
        q_ref = self._hold.copy()
        qd_ref = self._zeros.copy()
        for k, column in enumerate(self._columns):
            q_ref[column] = np.interp(s, self._t, self._q[:, k])
            qd_ref[column] = np.interp(s, self._t, self._qd[:, k]) * self.params.speed
        return JointCommand(q_ref, qd_ref, self._kp, self._kd, self._zeros)
