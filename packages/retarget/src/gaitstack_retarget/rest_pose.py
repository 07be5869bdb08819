"""The same motion re-expressed on another rest pose (a T-pose, an A-pose, a rest facing +y).

A rig's rest pose is its zero pose: the offsets say where each joint sits when every rotation is
the identity. Turning joint j's rest frame by a world rotation ``W_j`` (the whole subtree below it
with it, e.g. an arm raised to the side for a T-pose) changes the file but not the motion:

    offset'_c = W_j offset_c            for each child c of j (the offset rides on j's frame)
    R'_j(t)   = R_j(t) W_j^-1           (world rotations: the same points reached)
    r'_j(t)   = W_p r_j(t) W_j^-1       (local rotations, p the parent; the root's rotation R'_root)

so positions by forward kinematics are unchanged. ``W`` of a joint not named is its parent's (a
turned subtree turns as one). Used to make test clips with the rest poses of other exporters and by
users to hand a clip to tools that expect a T-pose.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.spatial.transform import Rotation

from gaitstack_retarget.motion_clip import MotionClip, Skeleton, rotation_to_wxyz, wxyz_to_rotation


def repose(clip: MotionClip, turns: dict[str, Rotation]) -> MotionClip:
    """``clip`` on a rest pose whose joints ``turns`` {joint name: W_j} are turned (world, at rest);
    the positions of every joint over the motion stay the same."""
    sk = clip.skeleton
    for name in turns:
        sk.index(name, where="repose")
    w: list[Rotation] = []
    for k, parent in enumerate(sk.parents):
        w.append(turns.get(sk.names[k], w[parent] if parent >= 0 else Rotation.identity()))
    offsets = np.array([w[p].apply(sk.offsets[k]) if p >= 0 else sk.offsets[k] for k, p in enumerate(sk.parents)])
    world = clip.world_rotations
    t = clip.n_frames
    local = np.empty_like(clip.local_rot)
    root_rot = clip.root_rot
    for k, parent in enumerate(sk.parents):
        if parent < 0:
            root_rot = rotation_to_wxyz(world[k] * w[k].inv(), (t,))
            local[:, k] = clip.local_rot[:, k]
        else:
            local[:, k] = rotation_to_wxyz(w[parent] * wxyz_to_rotation(clip.local_rot[:, k]) * w[k].inv(), (t,))
    return replace(
        clip,
        skeleton=Skeleton(sk.names, sk.parents, offsets),
        root_rot=root_rot,
        local_rot=local,
        notes=clip.notes + ("rest pose re-expressed",),
    )


def t_pose_turns(clip: MotionClip, shoulders: tuple[str, str], degrees: float = 90.0) -> dict[str, Rotation]:
    """Turns that raise the arms of a clip whose rest arms hang down sideways by ``degrees`` (90: a
    T-pose, 45: an A-pose); ``shoulders`` (left, right) are the upper arms' joints."""
    left, right = shoulders
    lift = Rotation.from_euler("x", degrees, degrees=True)  # down (-z) toward the left (+y)
    return {left: lift, right: lift.inv()}
