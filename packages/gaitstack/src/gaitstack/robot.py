"""Robot descriptions: a robot folder's ``robot.toml`` read, validated and tied to its MJCF.

A robot folder holds ``<name>.xml`` (MJCF with primitive collision geoms, a free-floating base and one
actuator per actuated joint), ``robot.toml`` and ``README.md``. ``robot.toml``::

    name = "a1"
    mjcf = "a1.xml"
    base_body = "trunk"
    nominal_base_height = 0.30   # [m] base height when standing at the stand pose on flat ground
    leg_length = 0.40            # [m] hip to foot, fully stretched

    [joint_groups]               # every actuated joint exactly once, in actuator order
    FR = ["FR_hip_joint", "FR_thigh_joint", "FR_calf_joint"]

    [feet]                       # one entry per foot: leg name -> site and contact geom
    FR = { site = "FR_foot", geom = "FR_foot" }

    [poses]                      # full lists, or one list per joint group
    stand = { FR = [0.0, 0.9, -1.8], ... }

    [pd]                         # [N m/rad], [N m s/rad]: scalars or one list per group
    kp = 60.0
    kd = 2.0

    [torque_limits]              # [N m], must equal the MJCF actuators' forcerange
    FR = [33.5, 33.5, 33.5]

    [fall]                       # fall detection thresholds
    min_base_height = 0.12       # [m]
    max_tilt = 1.0               # [rad] angle between body z and world z

Joints that are not actuated (passive compliance) may exist in the MJCF; they are listed in
``passive_joints`` and appear in ``q`` after no actuated joint: :class:`RobotState` carries only the
actuated joints.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from gaitstack.errors import RobotModelError
from gaitstack.specs import Params
from gaitstack.text_files import read_utf8

PerJoint = float | list[float] | dict[str, list[float]]


class RobotParams(Params):
    """Parameters of a manifest's ``[robot]`` table (besides ``name``)."""

    initial_pose: str = Field("stand", description="robot.toml pose the robot starts in")
    base_position: tuple[float, float] | None = Field(
        None, description="initial base (x, y) [m]; default: the robot folder's origin (0, 0)"
    )
    base_yaw: float = Field(0.0, description="initial heading [rad]")
    base_height: float | None = Field(
        None, description="initial base height above the terrain [m]; default nominal_base_height"
    )


class FootEntry(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    site: str
    geom: str


class FallThresholds(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    min_base_height: float = Field(..., gt=0, description="[m] a base below this height has fallen")
    max_tilt: float = Field(1.0, gt=0, le=np.pi, description="[rad] tilt of body z from world z")


class PDGains(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    kp: PerJoint
    kd: PerJoint

    @field_validator("kp", "kd")
    @classmethod
    def _not_negative(cls, value: PerJoint) -> PerJoint:
        """A negative gain pushes the joint away from its target: refused (0 leaves a joint free)."""
        if isinstance(value, dict):
            values = [v for group in value.values() for v in group]
        else:
            values = value if isinstance(value, list) else [value]
        if any(v < 0 for v in values):
            raise ValueError(f"gains must not be negative, got {min(values)}")
        return value


class RobotToml(BaseModel):
    """Schema of robot.toml."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    name: str
    mjcf: str
    summary: str = ""
    base_body: str
    nominal_base_height: float = Field(..., gt=0)
    leg_length: float = Field(..., gt=0)
    joint_groups: dict[str, list[str]]
    passive_joints: list[str] = []
    feet: dict[str, FootEntry]
    poses: dict[str, list[float] | dict[str, list[float]]]
    pd: PDGains
    torque_limits: PerJoint
    fall: FallThresholds

    @field_validator("poses")
    @classmethod
    def _needs_stand(cls, poses: dict) -> dict:
        if "stand" not in poses:
            raise ValueError("robot.toml needs a 'stand' pose in [poses]")
        return poses


@dataclass(frozen=True)
class RobotDescription:
    """A robot folder, validated. Arrays are in actuated-joint order (the joint groups, flattened)."""

    folder: Path
    config: RobotToml

    @classmethod
    def from_folder(cls, folder: Path | str) -> RobotDescription:
        folder = Path(folder)
        toml_path = folder / "robot.toml"
        if not toml_path.is_file():
            raise RobotModelError(
                f"no robot.toml in robot folder '{folder}'",
                where=str(folder),
                fix="A robot folder holds <name>.xml, robot.toml and README.md",
            )
        try:
            raw = tomllib.loads(read_utf8(toml_path, "robot.toml"))
        except tomllib.TOMLDecodeError as exc:
            raise RobotModelError(f"malformed TOML: {exc}", where=str(toml_path)) from None
        try:
            config = RobotToml.model_validate(raw)
        except ValidationError as exc:
            err = exc.errors()[0]
            loc = ".".join(str(p) for p in err["loc"])
            raise RobotModelError(err["msg"], where=f"{toml_path}:{loc}") from None
        description = cls(folder, config)
        description._check_lengths()
        return description

    # -- names --------------------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self.config.name

    @property
    def mjcf_path(self) -> Path:
        return self.folder / self.config.mjcf

    @cached_property
    def joint_names(self) -> tuple[str, ...]:
        """Actuated joints in order (n,)."""
        return tuple(j for group in self.config.joint_groups.values() for j in group)

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @cached_property
    def foot_names(self) -> tuple[str, ...]:
        return tuple(self.config.feet)

    @cached_property
    def foot_sites(self) -> tuple[str, ...]:
        return tuple(f.site for f in self.config.feet.values())

    @cached_property
    def foot_geoms(self) -> tuple[str, ...]:
        return tuple(f.geom for f in self.config.feet.values())

    def group_indices(self, group: str) -> np.ndarray:
        """Indices into the joint vector of one joint group."""
        if group not in self.config.joint_groups:
            raise RobotModelError(
                f"unknown joint group '{group}'",
                where=f"{self.name}/robot.toml",
                choices=self.config.joint_groups,
                got=group,
            )
        names = set(self.config.joint_groups[group])
        return np.array([i for i, j in enumerate(self.joint_names) if j in names])

    # -- per-joint values -----------------------------------------------------------------------
    def per_joint(self, value: PerJoint, what: str) -> np.ndarray:
        """(n,) values in robot.toml joint order from one value, a list of n, or a per-group table
        (the forms robot.toml accepts); ``what`` names the setting in errors."""
        return self._per_joint(value, what)

    def _per_joint(self, value: PerJoint, what: str) -> np.ndarray:
        n = self.n_joints
        if isinstance(value, (int, float)):
            return np.full(n, float(value))
        if isinstance(value, list):
            if len(value) != n:
                raise RobotModelError(
                    f"{what} has {len(value)} values, the robot has {n} actuated joints",
                    where=f"{self.folder / 'robot.toml'}",
                )
            return np.asarray(value, dtype=float)
        groups = self.config.joint_groups
        missing = set(groups) - set(value)
        unknown = set(value) - set(groups)
        if missing or unknown:
            raise RobotModelError(
                f"{what} must give every joint group once (missing {sorted(missing)}, unknown {sorted(unknown)})",
                where=f"{self.folder / 'robot.toml'}",
                choices=groups,
            )
        out = []
        for group, joints in groups.items():
            values = value[group]
            if len(values) != len(joints):
                raise RobotModelError(
                    f"{what}.{group} has {len(values)} values for {len(joints)} joints",
                    where=f"{self.folder / 'robot.toml'}",
                )
            out.extend(values)
        return np.asarray(out, dtype=float)

    def _check_lengths(self) -> None:
        for pose in self.config.poses:
            self.pose(pose)
        _ = self.kp, self.kd, self.torque_limits  # validate their lengths now
        if len(set(self.joint_names)) != self.n_joints:
            raise RobotModelError("a joint appears twice in joint_groups", where=str(self.folder / "robot.toml"))

    def pose(self, name: str) -> np.ndarray:
        """A named joint pose (n,) [rad]."""
        if name not in self.config.poses:
            raise RobotModelError(
                f"unknown pose '{name}'",
                where=f"robot '{self.name}'",
                choices=self.config.poses,
                got=name,
                fix=f"Add it to [poses] in {self.folder / 'robot.toml'} or pick an existing one",
            )
        return self._per_joint(self.config.poses[name], f"poses.{name}")

    @cached_property
    def kp(self) -> np.ndarray:
        """Default joint stiffness (n,) [N m/rad]."""
        return self._per_joint(self.config.pd.kp, "pd.kp")

    @cached_property
    def kd(self) -> np.ndarray:
        """Default joint damping (n,) [N m s/rad]."""
        return self._per_joint(self.config.pd.kd, "pd.kd")

    @cached_property
    def torque_limits(self) -> np.ndarray:
        """Actuator torque limits (n,) [N m]."""
        return self._per_joint(self.config.torque_limits, "torque_limits")

    @property
    def nominal_base_height(self) -> float:
        return self.config.nominal_base_height
