"""Clip -> robot reference: joint mapping or keypoint IK, ground alignment, optional foot lock.

1. Source keypoints are scaled by robot / source leg length and shifted so that the floor sits at
   z = 0: the lowest ankle height that is not an outlier (``robust_floor``) is put at the
   robot's ankle height above its sole, so that a few bad frames with a foot under the floor do not
   lift the whole clip (the IK holds those frames' feet toward the floor).
2. ``joint-map``: joints from :func:`~gaitstack_retarget.joint_mapping.map_joints` (by body segment
   from the canonical pose for a recognised skeleton, ``canonical_pose.py``), the root from the
   scaled source root. ``ik``: :class:`~gaitstack_retarget.keypoint_ik.KeypointIK` on pelvis, ankles
   and hands, seeded each frame by the joint-map result.
3. Foot lock (``ik`` only): stance phases are detected on the source ankles (low and slow); during
   each, the ankle target is pinned to the phase's mean position at ankle height, the foot is held
   flat, and every ankle target keeps at least ankle height (the foot-floor limit).
4. Ground alignment: the root is lowered or raised so the lowest sole point of the clip is at z = 0
   (no corner of a foot box below the floor on any frame).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal

import numpy as np
from gaitstack import RobotDescription, wrap_angle
from scipy.spatial.transform import Rotation

from gaitstack_retarget.canonical_pose import canonical_orientations, rest_pose_summary, segment_rotations
from gaitstack_retarget.joint_mapping import map_joints
from gaitstack_retarget.keypoint_ik import Floor, KeypointIK
from gaitstack_retarget.motion_clip import MotionClip, rotation_to_wxyz, wxyz_to_rotation
from gaitstack_retarget.pelvis_frame import heading, pelvis_rotation, with_heading
from gaitstack_retarget.robot_kinematics import RobotKinematics
from gaitstack_retarget.role_mapping import choose_mapping
from gaitstack_retarget.sole_corners import sole_corners

Method = Literal["joint-map", "ik"]


@dataclass
class RetargetResult:
    method: str
    fps: float
    joint_names: tuple[str, ...]
    root_pos: np.ndarray  # (T, 3) [m]
    root_quat: np.ndarray  # (T, 4) (w, x, y, z)
    q: np.ndarray  # (T, n) [rad]
    foot_contact: np.ndarray  # (T, 2) bool, from the source's stance detection
    keypoint_names: tuple[str, ...]
    source_keypoints: np.ndarray  # (T, k, 3) scaled, aligned targets [m]
    robot_keypoints: np.ndarray  # (T, k, 3) [m]
    metrics: dict = field(default_factory=dict)
    root_ground: np.ndarray | None = None  # (T,) ground height under the pelvis [m] (slope references)


def robust_floor(heights: np.ndarray, spread: float = 3.0, least: float = 0.003) -> float:
    """The lowest of (T, feet) foot heights [m] that is not an outlier: the height that stands on the
    floor. The lowest fifth of the samples (the stance phases) give a median ``m`` and a median
    absolute deviation ``d``; samples below ``m - spread * max(d, least)`` are outliers (a dropped
    frame, a swapped marker). On a clean clip this is the minimum."""
    z = np.sort(np.asarray(heights, dtype=float).ravel())
    low = z[: max(1, len(z) // 5)]
    m = float(np.median(low))
    bound = m - spread * max(float(np.median(np.abs(low - m))), least)
    return float(z[z >= bound].min())


def stance_mask(
    ankles: np.ndarray, fps: float, height: float, height_margin: float = 0.03, speed: float = 0.3
) -> np.ndarray:
    """(T, n_feet) bool: ankle within ``height_margin`` of its lowest and slower than ``speed`` [m/s]."""
    vel = np.gradient(ankles[..., :2], 1.0 / fps, axis=0)
    return (ankles[..., 2] < height + height_margin) & (np.linalg.norm(vel, axis=-1) < speed)


def _intervals(mask: np.ndarray) -> list[tuple[int, int]]:
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return list(zip(edges[::2], edges[1::2]))


def retarget(
    clip: MotionClip,
    robot: RobotDescription,
    method: Method = "ik",
    *,
    mapping_path: Path | None = None,
    foot_lock: bool = False,
    slope_deg: float = 0.0,
    crouch_depth: float = 0.0,
) -> RetargetResult:
    """Retarget ``clip`` onto ``robot``. ``slope_deg`` (ik) derives the same motion on a constant
    incline along the direction of travel (+x of the clip after alignment), a reference the clips do
    not contain: every keypoint target is raised by the ground height under it, ``h(x) = tan(slope) x``,
    stance feet are pinned onto the incline, and IK finds the joint angles (more knee and ankle uphill,
    less downhill). The result's ``root_ground`` (T,) is the ground height under the pelvis, so the
    reference's pelvis height can be read relative to the ground.

    ``crouch_depth`` [m] (ik) derives a crouched version of the motion, which no walking clip holds at
    its own cadence: every keypoint target but the feet (pelvis, hands) lowered by that much, the feet
    where the clip put them, so that IK bends hips, knees and ankles to reach them (the pelvis and head
    run ``crouch_depth`` lower; the metrics' ``max_head_height_m`` says how high the head goes)."""
    mapping, recognised = choose_mapping(clip.skeleton, robot, method, mapping_path, where=clip.source or "clip")
    mapping.check_source(clip)
    source_pelvis = None  # (T,) the pelvis frame read from the hips and neck, where the roles are known
    if recognised is not None:
        idx = {r: clip.skeleton.index(recognised.joint(r)) for r in ("left_hip", "right_hip", "neck")}
        source_pelvis = pelvis_rotation(*(clip.keypoints[:, idx[r]] for r in ("left_hip", "right_hip", "neck")))
    # the root: with a segment mapping the pelvis' rotation from the canonical pose (the file's rest
    # pose and axes removed); with a mapping by file joints the file's root rotation (its conventions
    # are the mapping's); with none, the file root's tilt with the heading of the body's pelvis frame
    root_wxyz = clip.root_rot
    segments, rest_pose = None, None
    if mapping.spec.sources == "segments":
        assert recognised is not None  # choose_mapping recognises the skeleton for a segment mapping
        canonical = canonical_orientations(clip, recognised)
        pelvis, segments = segment_rotations(clip, recognised, canonical)
        rest_pose = rest_pose_summary(canonical)
        root_wxyz = rotation_to_wxyz(pelvis, (clip.n_frames,))
    elif not mapping.spec.joints and source_pelvis is not None:
        root_wxyz = rotation_to_wxyz(
            with_heading(wxyz_to_rotation(clip.root_rot), heading(source_pelvis)), (clip.n_frames,)
        )
    kin = RobotKinematics(robot)
    spec = mapping.spec
    start = time.perf_counter()
    scale = mapping.source_scale(clip)
    q_map, clipped_share = map_joints(clip, mapping, robot, kin.limits, segments)
    names = tuple(spec.keypoints)
    src_idx = [clip.skeleton.index(spec.keypoints[n]) for n in names]
    targets = clip.keypoints[:, src_idx] * scale  # (T, k, 3)
    feet_k = [names.index(f) for f in spec.scale.feet]
    shift = robust_floor(targets[:, feet_k, 2]) - spec.scale.ankle_height
    targets[..., 2] -= shift
    root_pos = clip.root_pos * scale - np.array([0.0, 0.0, shift])
    contact = stance_mask(targets[:, feet_k], clip.fps, spec.scale.ankle_height)
    if crouch_depth:
        if method != "ik" or crouch_depth < 0:
            from gaitstack import GaitstackError

            raise GaitstackError(
                f"a crouched reference needs the ik method and a depth >= 0 [m], got {method} and {crouch_depth}",
                where="--crouch",
                fix="Use --method ik and a depth such as 0.12",
            )
        upper = [i for i in range(len(names)) if i not in feet_k]
        targets[:, upper, 2] -= crouch_depth
        root_pos = root_pos - np.array([0.0, 0.0, crouch_depth])
    grade = float(np.tan(np.radians(slope_deg)))
    if grade != 0.0:
        if method != "ik":
            from gaitstack import GaitstackError

            raise GaitstackError("a slope reference needs the ik method", where="--slope", fix="Use --method ik")
        x0 = root_pos[0, 0]
        targets[..., 2] += grade * (targets[..., 0] - x0)  # (T, k) ground under each keypoint
        root_pos[:, 2] += grade * (root_pos[:, 0] - x0)
    seeds = np.array([kin.configuration(root_pos[t], root_wxyz[t], q_map[t]) for t in range(clip.n_frames)])
    corners = sole_corners(robot, list(spec.scale.soles))
    sole_points = [
        (kin.frame_id(f), corners[f][corners[f][:, 2] <= corners[f][:, 2].min() + 1e-9]) for f in spec.scale.soles
    ]
    iterations = 0
    if method == "joint-map":
        qs = seeds
    else:
        ik_targets = targets.copy()
        foot_rot: list[dict[int, np.ndarray]] = [{} for _ in range(clip.n_frames)]
        if foot_lock:
            foot_ids = [kin.frame_id(f) for f in spec.scale.feet]
            for i, k in enumerate(feet_k):
                for a, b in _intervals(contact[:, i]):
                    pinned = ik_targets[a:b, k].mean(axis=0)
                    pinned[2] = spec.scale.ankle_height + grade * (pinned[0] - root_pos[0, 0])
                    ik_targets[a:b, k] = pinned
                    incline = Rotation.from_euler("y", -np.arctan(grade))  # the sole along the ground
                    for t in range(a, b):  # flat on the ground, yaw of the pelvis
                        yaw = wxyz_to_rotation(root_wxyz[t]).as_euler("ZYX")[0][0]
                        foot_rot[t][foot_ids[i]] = (incline * Rotation.from_euler("z", yaw)).as_matrix()
            floor = spec.scale.ankle_height + grade * (ik_targets[:, feet_k, 0] - root_pos[0, 0])
            ik_targets[:, feet_k, 2] = np.maximum(ik_targets[:, feet_k, 2], floor)

        def solver(iterations_scale: int = 1) -> KeypointIK:
            made = KeypointIK(
                kin,
                list(names),
                spec.scale.feet,
                root_frame=names[0],
                frame_weights=spec.guides,
                joint_regularization=spec.regularization,
            )
            made.w = replace(made.w, iterations=iterations_scale * made.w.iterations)
            return made

        ik = solver()
        floor = Floor(0.0, grade, float(root_pos[0, 0]), tuple(sole_points))  # the targets' floor: z = 0 at x0
        qs = np.empty_like(seeds)
        # Without a joint-space seed (a skeleton known only by its roles) the first frame starts from
        # the robot's zero pose and is given ten times the iterations; every later frame starts from the
        # previous solution, which is also its regularisation target (smoothness instead of the seed)
        first = ik if spec.joints else solver(10)
        for t in range(clip.n_frames):
            root_rot = wxyz_to_rotation(root_wxyz[t]).as_matrix()[0]
            warm = None if t == 0 else np.concatenate([seeds[t, :7], qs[t - 1, 7:]])  # warm joints
            target_q = seeds[t] if spec.joints or warm is None else warm
            qs[t], used = (first if t == 0 else ik).solve(target_q, ik_targets[t], root_rot, foot_rot[t], floor, warm)
            iterations += used
    elapsed = time.perf_counter() - start
    sole_ids = [kin.frame_id(f) for f in spec.scale.soles]
    soles = kin.trajectory_positions(qs, sole_ids)
    x_start = qs[0, 0]
    box = kin.trajectory_points(qs, sole_points)  # (T, 2, c, 3) the foot boxes' bottom corners
    box_height = box[..., 2] - grade * (box[..., 0] - x_start)  # above the (inclined) ground
    ground = box_height.min()  # the lowest corner onto the ground: no corner below it
    qs[:, 2] -= ground
    soles[..., 2] -= ground
    lowest = box_height.min(axis=-1) - ground  # (T, 2) each foot's lowest corner above the ground [m]
    frame_ids = [kin.frame_id(n) for n in names]
    robot_kp = kin.trajectory_positions(qs, frame_ids)
    head = kin.trajectory_positions(qs, [kin.frame_id(spec.scale.head)])[:, 0]
    parts = [kin.split(q) for q in qs]
    root_ground = grade * (qs[:, 0] - x_start)  # (T,) ground height under the pelvis [m]
    root_out = np.array([p[0] for p in parts])
    quat_out = np.array([p[1] for p in parts])
    joints_out = np.array([p[2] for p in parts])
    heading_error = None  # max |robot pelvis yaw - source pelvis yaw| over the clip [deg]
    if source_pelvis is not None:
        diff = heading(wxyz_to_rotation(quat_out)) - heading(source_pelvis)
        heading_error = float(np.degrees(np.abs(wrap_angle(diff)).max()))
    violations = int(((joints_out < kin.limits[:, 0] - 1e-9) | (joints_out > kin.limits[:, 1] + 1e-9)).sum())
    rms = {
        g: float(
            np.sqrt(
                np.mean(
                    np.sum(
                        (robot_kp[:, [names.index(f) for f in frames]] - targets[:, [names.index(f) for f in frames]])
                        ** 2,
                        axis=-1,
                    )
                )
            )
        )
        for g, frames in spec.groups.items()
    }
    # sliding: sole speed between consecutive frames that are both in stance (no boundary smearing)
    step = np.linalg.norm(np.diff(soles[..., :2], axis=0), axis=-1) * clip.fps  # (T-1, 2) [m/s]
    both = contact[1:] & contact[:-1]
    metrics = {
        "method": method,
        "source_skeleton": recognised.name if recognised else f"{mapping.spec.source_skeleton} ({mapping.path.name})",
        "source_rest_pose": rest_pose,  # what the canonical pose corrected (segment mappings), else None
        "pelvis_heading_error_deg": heading_error,
        "slope_deg": float(slope_deg),
        "crouch_depth_m": float(crouch_depth),
        "foot_lock": bool(foot_lock),
        "frames": clip.n_frames,
        "fps": clip.fps,
        "scale": scale,
        "joint_limit_violations": violations,
        "clipped_share_joint_map": clipped_share,
        "rms_keypoint_error_m": rms,
        "stance_sliding_m_per_s": float(step[both].mean()) if both.any() else None,
        "floor_shift_m": float(-ground),  # the motion was raised this much so no foot-box corner is below the floor
        "stance_hovering_m": float(lowest[contact].mean()) if contact.any() else None,  # lowest box corner
        "time_per_frame_s": elapsed / clip.n_frames,
        "ik_iterations_mean": iterations / clip.n_frames if method == "ik" else 0,
        "max_head_height_m": float(head[:, 2].max()),
        "notes": list(clip.notes),
    }
    return RetargetResult(
        method,
        clip.fps,
        robot.joint_names,
        root_out,
        quat_out,
        joints_out,
        contact,
        names,
        targets,
        robot_kp,
        metrics,
        root_ground if grade != 0.0 else None,
    )
