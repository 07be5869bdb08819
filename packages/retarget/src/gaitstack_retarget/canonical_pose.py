"""Body-segment rotations of any recognised skeleton, measured from one canonical pose.

A joint-space mapping reads Euler angles of local rotations, which mean something only against a
rest pose: DeepMimic's zero pose stands with the limbs straight down, facing +x, as the robot's
does; a Mixamo rig's is a T-pose, an Acclaim skeleton's whatever its ASF says, and an exporter may
face the rest pose along any axis. This module measures every skeleton from the same pose (the
robot's zero pose), so one mapping by body segment serves them all (``[joints]`` of the robot's
``retarget/roles.toml``, ``sources = "segments"``).

Segments (``SEGMENTS``): the pelvis, the chest (the neck joint's parent: DeepMimic's ``chest``, a
HumanIK rig's ``Spine2``, Acclaim's ``thorax``), and per side the thigh (``<side>_hip``), shank
(``_knee``), foot (``_ankle``), upper arm (``_shoulder``) and forearm (``_elbow``), each carried by
the joint of its role. With ``G_j(t)`` the world rotation of segment j's joint (the clip's forward
kinematics; every rotation is the identity at the clip's zero pose, its rest pose):

    Y      = Rz(pi/2 - atan2(l_y, l_x)),  l = p_left_hip - p_right_hip at rest   (the rest turned to face +x)
    C_j    = the shortest rotation taking Y d_j onto the canonical direction c_j     (d_j: the segment's
             direction at rest, joint to the next role's joint; c_j: down for thighs, shanks and
             arms, up for the chest; C_j = I for the pelvis and feet, which have no such direction)
    K_j    = C_j Y                         (the segment's orientation in the canonical pose)
    R_j(t) = G_j(t) K_j^-1                 (the segment's rotation from the canonical pose, world)
    L_j(t) = R_parent(j)(t)^-1 R_j(t)      (relative to its parent segment: the "local rotation")

In the canonical pose every ``L_j`` is the identity; for DeepMimic clips (rest = canonical: Y = I,
C_j = I) ``L_j`` equals the file's local rotation of the joint, so the segment mapping reproduces the
DeepMimic joint-space mapping. The pelvis' ``R(t) = G(t) Y^-1`` is the root orientation of the
robot's pelvis (facing +x at rest). The feet keep the rest's pitch (a capture's rest stands on flat
feet); the twist of a limb about its own axis comes from the rig, as in any joint-space mapping.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from gaitstack import GaitstackError
from scipy.spatial.transform import Rotation

from gaitstack_retarget.motion_clip import MotionClip
from gaitstack_retarget.skeleton_roles import SIDES, RecognisedSkeleton

DOWN, UP = (0.0, 0.0, -1.0), (0.0, 0.0, 1.0)


@dataclass(frozen=True)
class Segment:
    parent: str | None  # parent segment; None for the pelvis
    toward: str | None  # the role whose joint gives the segment's direction at rest
    canonical: tuple[float, float, float] | None  # that direction in the canonical pose


SEGMENTS: dict[str, Segment] = {
    "pelvis": Segment(None, None, None),
    "chest": Segment("pelvis", "neck", UP),
    **{
        name: segment
        for side in SIDES
        for name, segment in (
            (f"{side}_hip", Segment("pelvis", f"{side}_knee", DOWN)),
            (f"{side}_knee", Segment(f"{side}_hip", f"{side}_ankle", DOWN)),
            (f"{side}_ankle", Segment(f"{side}_knee", None, None)),
            (f"{side}_shoulder", Segment("chest", f"{side}_elbow", DOWN)),
            (f"{side}_elbow", Segment(f"{side}_shoulder", f"{side}_wrist", DOWN)),
        )
    },
}
"""Segment -> its parent, the role it points toward at rest, and that direction in the canonical pose."""


def segment_joints(clip: MotionClip, recognised: RecognisedSkeleton) -> dict[str, int]:
    """{segment: index of the clip joint that carries it}; the chest is the neck joint's parent."""
    sk = clip.skeleton
    out = {name: sk.index(recognised.joint(name)) for name in SEGMENTS if name != "chest"}
    neck_parent = sk.parents[sk.index(recognised.joint("neck"))]
    out["chest"] = neck_parent if neck_parent >= 0 else out["pelvis"]
    return out


def rest_pose_summary(canonical: dict[str, Rotation]) -> dict:
    """What the canonical pose (``canonical_orientations``) corrects in a clip's rest pose: its facing
    (the yaw Y removes) [deg] and each segment's swing onto its canonical direction above 1 degree
    [deg] (a T-pose: the upper arms' 90)."""
    facing = canonical["pelvis"]  # the pelvis has no swing: K = Y
    swings = {name: float(np.degrees((k * facing.inv()).magnitude())) for name, k in canonical.items()}
    return {
        "facing_deg": float(np.degrees(-facing.as_euler("ZYX")[0])),
        "segment_swing_deg": {name: round(v, 1) for name, v in swings.items() if v > 1.0},
    }


def canonical_orientations(clip: MotionClip, recognised: RecognisedSkeleton) -> dict[str, Rotation]:
    """{segment: K_j}, each segment's orientation in the canonical pose (single rotations)."""
    joints = segment_joints(clip, recognised)
    rest = clip.skeleton.rest_positions()
    lateral = (
        rest[clip.skeleton.index(recognised.joint("left_hip"))]
        - rest[clip.skeleton.index(recognised.joint("right_hip"))]
    )
    if np.hypot(lateral[0], lateral[1]) < 1e-6:
        raise GaitstackError(
            "the rest pose's hips coincide in plan view: its facing cannot be read",
            where=clip.source or "clip",
            fix="Check the file's hip offsets, or pass --mapping FILE",
        )
    facing = Rotation.from_euler("z", np.pi / 2 - np.arctan2(lateral[1], lateral[0]))
    out = {}
    for name, segment in SEGMENTS.items():
        correction = Rotation.identity()
        if segment.toward is not None and segment.canonical is not None:
            direction = rest[clip.skeleton.index(recognised.joint(segment.toward))] - rest[joints[name]]
            if np.linalg.norm(direction) > 1e-6:
                # the rotation of least angle taking the rest direction onto the canonical one (scipy's for one pair)
                correction = Rotation.align_vectors([segment.canonical], [facing.apply(direction)])[0]
        out[name] = correction * facing
    return out


def segment_rotations(
    clip: MotionClip, recognised: RecognisedSkeleton, canonical: dict[str, Rotation] | None = None
) -> tuple[Rotation, dict[str, Rotation]]:
    """(R_pelvis (T,), {segment: L_j (T,)}): the pelvis' world rotation from the canonical pose and
    every other segment's rotation relative to its parent segment, per frame; ``canonical`` the
    segments' orientations in that pose where the caller has them (``canonical_orientations``)."""
    joints = segment_joints(clip, recognised)
    canonical = canonical or canonical_orientations(clip, recognised)
    world = clip.world_rotations
    from_canonical = {name: world[joints[name]] * canonical[name].inv() for name in SEGMENTS}
    local = {
        name: from_canonical[segment.parent].inv() * from_canonical[name]
        for name, segment in SEGMENTS.items()
        if segment.parent is not None
    }
    return from_canonical["pelvis"], local
