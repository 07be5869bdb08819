"""Joint-space retargeting: ``q_t = k_s * angle_t + k_0`` per robot joint, then the joint limits.

``angle_t`` is one Euler component (intrinsic order from the mapping file) of a local rotation:
with ``sources = "joints"`` (the default) the named source joint's rotation in the clip file, whose
rest pose must be the robot's zero pose (DeepMimic's is); with ``sources = "segments"`` the named
body segment's rotation from the canonical pose (``canonical_pose``: any recognised skeleton, any
rest pose). The mapping file lives in the robot's folder (``retarget/<source>.toml``, and the
segment mapping in ``retarget/roles.toml``).
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from gaitstack import GaitstackError, RobotDescription
from pydantic import BaseModel, ConfigDict, Field, ValidationError
from scipy.spatial.transform import Rotation

from gaitstack_retarget.canonical_pose import SEGMENTS
from gaitstack_retarget.motion_clip import MotionClip, wxyz_to_rotation


class JointEntry(BaseModel):
    model_config = ConfigDict(extra="forbid")
    source: str
    order: str = Field(..., pattern=r"^[XYZ]{3}$")
    axis: str = Field(..., pattern=r"^[XYZ]$")
    scale: float = 1.0
    offset: float = 0.0


class ScaleEntry(BaseModel):
    model_config = ConfigDict(extra="forbid")
    source_leg: list[str]
    robot_leg: float
    ankle_height: float
    soles: list[str]
    feet: list[str]
    head: str


class MappingFile(BaseModel):
    model_config = ConfigDict(extra="forbid")
    source_skeleton: str
    sources: Literal["joints", "segments"] = "joints"  # what [joints].source names (module docstring)
    joints: dict[str, JointEntry]
    keypoints: dict[str, str]
    groups: dict[str, list[str]]
    scale: ScaleEntry
    guides: dict[str, float] = {}  # robot frame -> IK position weight (keypoints that guide a limb's bend)
    regularization: dict[str, float] = {}  # robot joint -> IK weight toward the seed (default IKWeights')


def check_joint_entries(joints: dict[str, JointEntry], robot: RobotDescription, path: Path, what: str) -> None:
    """Every mapped joint is the robot's and takes an axis of its Euler order."""
    unknown = [j for j in joints if j not in robot.joint_names]
    if unknown:
        raise GaitstackError(
            f"{what} names joints robot '{robot.name}' lacks: {unknown}",
            where=f"{path}: joints",
            choices=robot.joint_names,
            got=unknown[0],
        )
    for name, entry in joints.items():
        if entry.axis not in entry.order:
            raise GaitstackError(f"axis '{entry.axis}' is not in order '{entry.order}'", where=f"{path}: joints.{name}")


@dataclass(frozen=True)
class JointMapping:
    path: Path
    spec: MappingFile

    @classmethod
    def from_file(cls, path: Path | str, robot: RobotDescription) -> JointMapping:
        path = Path(path)
        if not path.is_file():
            raise GaitstackError(f"mapping file '{path}' does not exist", where="mapping")
        try:
            spec = MappingFile.model_validate(tomllib.loads(path.read_text()))
        except (tomllib.TOMLDecodeError, ValidationError) as exc:
            raise GaitstackError(f"invalid mapping file: {str(exc).splitlines()[0]}", where=str(path)) from None
        check_joint_entries(spec.joints, robot, path, "the mapping")
        return cls(path, spec)

    def check_source(self, clip: MotionClip) -> None:
        for name, entry in self.spec.joints.items():
            where = f"{self.path}: joints.{name}.source"
            if self.spec.sources == "joints":
                clip.skeleton.index(entry.source, where=where)
            elif entry.source not in SEGMENTS or entry.source == "pelvis":
                raise GaitstackError(
                    f"unknown body segment '{entry.source}'",
                    where=where,
                    choices=[n for n in SEGMENTS if n != "pelvis"],
                    got=entry.source,
                )
        for frame, joint in self.spec.keypoints.items():
            clip.skeleton.index(joint, where=f"{self.path}: keypoints.{frame}")

    def source_scale(self, clip: MotionClip) -> float:
        """Robot leg length / source leg length: the distances hip to knee to ankle between the
        chain's joints in the first frame (the same as the offsets' lengths where each joint is the
        next one's parent; right too where a skeleton puts twist joints between them)."""
        idx = [clip.skeleton.index(n) for n in self.spec.scale.source_leg]
        points = clip.keypoints[0, idx]
        length = float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
        if not length > 1e-6:
            raise GaitstackError(
                f"the source leg {self.spec.scale.source_leg} has no length", where=f"{self.path}: scale.source_leg"
            )
        return self.spec.scale.robot_leg / length


def map_joints(
    clip: MotionClip,
    mapping: JointMapping,
    robot: RobotDescription,
    limits: np.ndarray,
    segments: dict[str, Rotation] | None = None,
) -> tuple[np.ndarray, float]:
    """Robot joint trajectories (T, n) [rad] in robot.toml order, truncated to ``limits`` (n, 2);
    returns them and the share of samples that were clipped. A segment mapping reads ``segments``
    {segment: local rotation (T,)} (``canonical_pose.segment_rotations``)."""
    mapping.check_source(clip)
    if mapping.spec.sources == "segments" and segments is None:
        raise GaitstackError(
            "a segment mapping needs the clip's segment rotations (a recognised skeleton)", where=str(mapping.path)
        )
    t = clip.n_frames
    q = np.zeros((t, robot.n_joints))
    cache: dict[tuple[str, str], np.ndarray] = {}
    for name, entry in mapping.spec.joints.items():
        key = (entry.source, entry.order)
        if key not in cache:
            if segments is not None and mapping.spec.sources == "segments":
                rotation = segments[entry.source]
            else:
                rotation = wxyz_to_rotation(clip.local_rot[:, clip.skeleton.index(entry.source)])
            cache[key] = rotation.as_euler(entry.order)  # (T, 3) intrinsic
        angle = cache[key][:, entry.order.index(entry.axis)]
        q[:, robot.joint_names.index(name)] = entry.scale * angle + entry.offset
    clipped = (q < limits[:, 0]) | (q > limits[:, 1])
    return np.clip(q, limits[:, 0], limits[:, 1]), float(clipped.mean())
