"""The mapping of a recognised skeleton onto a robot, from the robot's ``retarget/roles.toml``.

The robot names its frame for each role it is retargeted on (pelvis, ankles, wrists) and maps its
joints onto body segments (``[joints]`` with ``sources = "segments"``: Euler components of each
segment's rotation from the canonical pose, ``canonical_pose.py``); the recognised skeleton
(``skeleton_roles.recognise``) names the clip's joint for each role. Together they make the same
``MappingFile`` a hand-written one is, for every recognised skeleton and rest pose: the ``joint-map``
method and the keypoint IK's seed. A robot whose roles file has no ``[joints]`` is retargeted by IK
alone, from its zero pose.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from gaitstack import GaitstackError, RobotDescription
from pydantic import BaseModel, ConfigDict, ValidationError

from gaitstack_retarget.joint_mapping import JointEntry, JointMapping, MappingFile, ScaleEntry, check_joint_entries
from gaitstack_retarget.skeleton_roles import ROLES, RecognisedSkeleton


class RobotScale(BaseModel):
    model_config = ConfigDict(extra="forbid")
    robot_leg: float
    ankle_height: float
    soles: list[str]
    feet: list[str]
    head: str


class RobotRoles(BaseModel):
    model_config = ConfigDict(extra="forbid")
    joints: dict[str, JointEntry] = {}  # robot joint -> a body segment's Euler component (canonical_pose.SEGMENTS)
    keypoints: dict[str, str]  # role -> robot frame
    regularization: dict[str, float] = {}  # robot joint -> IK weight toward the seed
    groups: dict[str, list[str]]
    scale: RobotScale


def robot_roles(robot: RobotDescription) -> tuple[Path, RobotRoles]:
    path = robot.folder / "retarget" / "roles.toml"
    if not path.is_file():
        raise GaitstackError(
            f"robot '{robot.name}' has no keypoint roles for retargeting",
            where=str(path),
            fix="Write retarget/roles.toml in the robot's folder (see humanoid22's), or pass --mapping FILE",
        )
    try:
        roles = RobotRoles.model_validate(tomllib.loads(path.read_text()))
    except (tomllib.TOMLDecodeError, ValidationError) as exc:
        raise GaitstackError(f"invalid roles file: {str(exc).splitlines()[0]}", where=str(path)) from None
    check_joint_entries(roles.joints, robot, path, "the roles file")
    unknown = [r for r in roles.keypoints if r not in ROLES]
    if unknown:
        raise GaitstackError(
            f"unknown keypoint roles {unknown}", where=f"{path}: keypoints", choices=ROLES, got=unknown[0]
        )
    return path, roles


def mapping_from_roles(recognised: RecognisedSkeleton, robot: RobotDescription) -> JointMapping:
    """The mapping of ``recognised`` onto ``robot`` (roles the skeleton lacks are left out of the
    keypoints; the pelvis, ankles and wrists it always has)."""
    path, roles = robot_roles(robot)
    spec = MappingFile(
        source_skeleton=recognised.name,
        sources="segments",  # a roles file maps by body segment
        joints=roles.joints,
        keypoints={
            frame: recognised.roles[role] for role, frame in roles.keypoints.items() if role in recognised.roles
        },
        groups=roles.groups,
        regularization=roles.regularization,
        scale=ScaleEntry(
            source_leg=[recognised.roles[r] for r in ("left_hip", "left_knee", "left_ankle")],
            **roles.scale.model_dump(),
        ),
    )
    return JointMapping(path, spec)


def choose_mapping(
    clip_skeleton, robot: RobotDescription, method: str, mapping_path: Path | None, where: str = "clip"
) -> tuple[JointMapping, RecognisedSkeleton | None]:
    """The mapping to retarget a clip of ``clip_skeleton`` with, and the skeleton recognised (None
    with ``--mapping``): a given file; else the robot's own mapping file for the recognised
    skeleton (``retarget/*.toml`` whose ``source_skeleton`` is its name); else the mapping from the
    roles (``joint-map`` needs its ``[joints]``)."""
    from gaitstack_retarget.skeleton_roles import recognise

    if mapping_path is not None:
        given = JointMapping.from_file(mapping_path, robot)  # by segment, it needs the skeleton's roles
        return given, recognise(clip_skeleton, where=where) if given.spec.sources == "segments" else None
    recognised = recognise(clip_skeleton, where=where)
    own = {}
    for path in sorted((robot.folder / "retarget").glob("*.toml")):
        if path.name != "roles.toml":
            own[tomllib.loads(path.read_text()).get("source_skeleton")] = path
    if recognised.name in own:
        return JointMapping.from_file(own[recognised.name], robot), recognised
    mapping = mapping_from_roles(recognised, robot)
    if method != "ik" and not mapping.spec.joints:
        raise GaitstackError(
            f"the {method} method needs a joint-space mapping for the '{recognised.name}' skeleton; robot "
            f"'{robot.name}' has no [joints] in {mapping.path} and its own mapping files are for "
            f"{sorted(k for k in own if k)}",
            where=where,
            fix="Use --method ik (keypoints only), or pass --mapping FILE with a [joints] table",
        )
    return mapping, recognised
