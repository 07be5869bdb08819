"""A keypoint mapping built from a recognised skeleton's roles and the robot's ``retarget/roles.toml``.

The robot names its frame for each role it is retargeted on (pelvis, ankles, wrists, ...); the
recognised skeleton (``skeleton_roles.recognise``) names the clip's joint for each role; together
they make the same ``MappingFile`` a hand-written mapping is, without a joint-space part (no
``[joints]``: the keypoint IK starts from the robot's zero pose, and the ``joint-map`` method needs
a mapping file).
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from gaitstack import GaitstackError, RobotDescription
from pydantic import BaseModel, ConfigDict, ValidationError

from gaitstack_retarget.joint_mapping import JointMapping, MappingFile, ScaleEntry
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
    keypoints: dict[str, str]  # role -> robot frame
    guides: dict[str, float] = {}  # role -> IK position weight, for keypoints that guide the limbs
    regularization: dict[str, float] = {}  # robot joint -> IK weight toward the previous frame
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
    unknown = [r for r in roles.keypoints if r not in ROLES]
    if unknown:
        raise GaitstackError(
            f"unknown keypoint roles {unknown}", where=f"{path}: keypoints", choices=ROLES, got=unknown[0]
        )
    return path, roles


def mapping_from_roles(recognised: RecognisedSkeleton, robot: RobotDescription) -> JointMapping:
    """The keypoint mapping of ``recognised`` onto ``robot`` (roles the skeleton lacks are left out
    of the keypoints; the pelvis, ankles and wrists it always has)."""
    path, roles = robot_roles(robot)
    spec = MappingFile(
        source_skeleton=recognised.name,
        joints={},
        keypoints={
            frame: recognised.roles[role] for role, frame in roles.keypoints.items() if role in recognised.roles
        },
        groups=roles.groups,
        guides={
            roles.keypoints[r]: w for r, w in roles.guides.items() if r in recognised.roles and r in roles.keypoints
        },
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
    skeleton (``retarget/*.toml`` whose ``source_skeleton`` is its name: joint-space and keypoints);
    else, for ``ik``, the keypoint mapping from the roles."""
    from gaitstack_retarget.skeleton_roles import recognise

    if mapping_path is not None:
        return JointMapping.from_file(mapping_path, robot), None
    recognised = recognise(clip_skeleton, where=where)
    own = {}
    for path in sorted((robot.folder / "retarget").glob("*.toml")):
        if path.name != "roles.toml":
            own[tomllib.loads(path.read_text()).get("source_skeleton")] = path
    if recognised.name in own:
        return JointMapping.from_file(own[recognised.name], robot), recognised
    if method != "ik":
        raise GaitstackError(
            f"the {method} method needs a joint-space mapping for the '{recognised.name}' skeleton; robot "
            f"'{robot.name}' has them for {sorted(k for k in own if k)}",
            where=where,
            fix="Use --method ik (keypoints only), or pass --mapping FILE with a [joints] table",
        )
    return mapping_from_roles(recognised, robot), recognised
