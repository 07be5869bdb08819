"""Known mocap skeletons and the keypoint roles of their joints, recognised by name.

A role is an anatomical point a retargeter can target whatever the skeleton: the pelvis, hips,
knees, ankles, toes, shoulders, elbows, wrists, the neck and the head. A clip's joint *position* is
the point (BVH: the joint's origin; ASF/AMC: where the bone starts; DeepMimic: the joint), so the
role names the joint that sits there: in Acclaim files the hip is where ``lfemur`` starts, in
Mixamo's the shoulder is ``LeftArm`` (``LeftShoulder`` is the clavicle).

Names are compared normalised (lower case; a namespace such as ``mixamorig:`` or ``Armature|``
dropped; spaces, ``_``, ``-`` and ``.`` removed), so ``mixamorig:LeftUpLeg``, ``Left_Up_Leg`` and
``leftupleg`` match. The table is data: a skeleton that is not in it can be described with a
mapping file (``gaitstack retarget --mapping FILE``, the format in the package README's "Mapping
files").
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from gaitstack import GaitstackError

from gaitstack_retarget.motion_clip import Skeleton

SIDES = ("left", "right")
SIDED_ROLES = ("hip", "knee", "ankle", "toe", "shoulder", "elbow", "wrist")
ROLES: tuple[str, ...] = ("pelvis", "neck", "head") + tuple(f"{s}_{r}" for r in SIDED_ROLES for s in SIDES)
REQUIRED_ROLES: tuple[str, ...] = tuple(
    r for r in ROLES if not r.endswith("_toe") and r != "head"
)  # toes and the head are used when present (DeepMimic has no toe joint; some exports no head)


def _sided(left: dict[str, str], mirror: tuple[str, str]) -> dict[str, str]:
    """``left`` {role without side: joint name with the left marker} plus the right side, made by
    replacing ``mirror[0]`` with ``mirror[1]`` in each name."""
    out = {}
    for role, name in left.items():
        out[f"left_{role}"] = name
        out[f"right_{role}"] = name.replace(mirror[0], mirror[1], 1)
    return out


# joint names per role; roles a skeleton lacks are absent
KNOWN_SKELETONS: dict[str, dict[str, str]] = {
    "deepmimic-humanoid3d": {
        "pelvis": "root",
        "neck": "neck",
        **_sided(
            {
                "hip": "left_hip",
                "knee": "left_knee",
                "ankle": "left_ankle",
                "shoulder": "left_shoulder",
                "elbow": "left_elbow",
                "wrist": "left_wrist",
            },
            ("left", "right"),
        ),
    },
    # CMU and HDM05 Acclaim files (bones start at the joint they are named after the segment of)
    "acclaim-cmu": {
        "pelvis": "root",
        "neck": "lowerneck",
        "head": "head",
        **_sided(
            {
                "hip": "lfemur",
                "knee": "ltibia",
                "ankle": "lfoot",
                "toe": "ltoes",
                "shoulder": "lhumerus",
                "elbow": "lradius",
                "wrist": "lwrist",
            },
            ("l", "r"),
        ),
    },
    # Mixamo, MotionBuilder / HumanIK, the CMU BVH conversions (cgspeed), Rokoko's HIK export
    "humanik": {
        "pelvis": "Hips",
        "neck": "Neck",
        "head": "Head",
        **_sided(
            {
                "hip": "LeftUpLeg",
                "knee": "LeftLeg",
                "ankle": "LeftFoot",
                "toe": "LeftToeBase",
                "shoulder": "LeftArm",
                "elbow": "LeftForeArm",
                "wrist": "LeftHand",
            },
            ("Left", "Right"),
        ),
    },
    "smpl": {
        "pelvis": "Pelvis",
        "neck": "Neck",
        "head": "Head",
        **_sided(
            {
                "hip": "L_Hip",
                "knee": "L_Knee",
                "ankle": "L_Ankle",
                "toe": "L_Foot",
                "shoulder": "L_Shoulder",
                "elbow": "L_Elbow",
                "wrist": "L_Wrist",
            },
            ("L_", "R_"),
        ),
    },
    "smplx": {
        "pelvis": "pelvis",
        "neck": "neck",
        "head": "head",
        **_sided(
            {
                "hip": "left_hip",
                "knee": "left_knee",
                "ankle": "left_ankle",
                "toe": "left_foot",
                "shoulder": "left_shoulder",
                "elbow": "left_elbow",
                "wrist": "left_wrist",
            },
            ("left", "right"),
        ),
    },
    "blender-rigify": {
        "pelvis": "spine",
        "neck": "spine.004",
        "head": "spine.006",
        **_sided(
            {
                "hip": "thigh.L",
                "knee": "shin.L",
                "ankle": "foot.L",
                "toe": "toe.L",
                "shoulder": "upper_arm.L",
                "elbow": "forearm.L",
                "wrist": "hand.L",
            },
            (".L", ".R"),
        ),
    },
    "unreal-mannequin": {
        "pelvis": "pelvis",
        "neck": "neck_01",
        "head": "head",
        **_sided(
            {
                "hip": "thigh_l",
                "knee": "calf_l",
                "ankle": "foot_l",
                "toe": "ball_l",
                "shoulder": "upperarm_l",
                "elbow": "lowerarm_l",
                "wrist": "hand_l",
            },
            ("_l", "_r"),
        ),
    },
}


def normalise(name: str) -> str:
    """Lower case, the namespace (up to the last ``:`` or ``|``) dropped, separators removed."""
    return re.sub(r"[\s_\-.]", "", re.split(r"[:|]", name)[-1]).lower()


@dataclass(frozen=True)
class RecognisedSkeleton:
    name: str  # a KNOWN_SKELETONS key
    roles: dict[str, str]  # role -> the clip's own joint name

    def joint(self, role: str) -> str:
        return self.roles[role]


def recognise(skeleton: Skeleton, where: str = "clip") -> RecognisedSkeleton:
    """The known skeleton whose required roles all name joints of ``skeleton`` (the one filling the
    most roles when several do). Raises one paragraph naming the closest skeleton and the roles it
    could not fill, and how to write a mapping, when none fits. The DeepMimic skeleton's lower-case
    joint names are a subset of SMPL-X's, so a tie goes to the skeleton listed first."""
    by_norm = {normalise(n): n for n in skeleton.names}
    best: tuple[int, str, dict[str, str], list[str]] | None = None
    for name, table in KNOWN_SKELETONS.items():
        found = {role: by_norm[normalise(j)] for role, j in table.items() if normalise(j) in by_norm}
        missing = [r for r in REQUIRED_ROLES if r not in found]
        score = len(found) - 100 * len(missing)
        if best is None or score > best[0]:
            best = (score, name, found, missing)
    assert best is not None
    _, name, found, missing = best
    if missing:
        table = KNOWN_SKELETONS[name]
        raise GaitstackError(
            f"unrecognised skeleton ({len(skeleton.names)} joints: {', '.join(skeleton.names[:12])}"
            + (", ..." if len(skeleton.names) > 12 else "")
            + f"); the closest known one, '{name}', has no joint for the roles "
            + ", ".join(f"{r} (expected '{table[r]}')" for r in missing),
            where=where,
            choices=list(KNOWN_SKELETONS),
            fix="Pass --mapping FILE: a TOML (gaitstack-retarget's README, 'Mapping files') whose [keypoints] "
            "name the clip's joint for each robot frame and [scale].source_leg the hip, knee and ankle",
        )
    return RecognisedSkeleton(name, found)


def renaming(source: str, target: str, prefix: str = "") -> dict[str, str]:
    """{joint of the ``source`` skeleton: the same role's joint of the ``target``} for every role both
    name (``prefix`` before each target name, e.g. ``mixamorig:``): a clip of one convention renamed
    into another (tests, the retarget report). Joints without a role keep their names."""
    a, b = KNOWN_SKELETONS[source], KNOWN_SKELETONS[target]
    return {a[role]: prefix + b[role] for role in a if role in b}
