"""BVH (Biovision hierarchy) files.

HIERARCHY: ``ROOT``/``JOINT`` blocks with ``OFFSET`` and ``CHANNELS``, ``End Site`` leaves (kept as
``<parent>_end`` joints). MOTION: ``Frames``, ``Frame Time`` [s], then one line of channel values
per frame. Rotation channels (degrees) compose in the order listed: ``Zrotation Xrotation
Yrotation`` is ``R = Rz Rx Ry`` (intrinsic). Units: ``units`` "m", "cm", "mm" or "inch"; up axis
"y" or "z" — a Y-up file is turned Z-up like every clip. Both "auto" by default: read from the rest
pose of a recognised skeleton (``skeleton_roles``): the up axis is the one the neck is furthest
above the ankles along, the unit the one that makes the leg (hip to knee to ankle) closest to a
human's 0.85 m; a skeleton that is not recognised is read as centimetres, Y up (most exports).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from gaitstack import GaitstackError
from scipy.spatial.transform import Rotation

from gaitstack_retarget.clip_text import read_clip_text
from gaitstack_retarget.deepmimic_loader import Y_UP_TO_Z_UP, _conjugate
from gaitstack_retarget.motion_clip import MotionClip, Skeleton, rotation_to_wxyz

UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "inch": 0.0254}
CHANNEL_NAMES = {f"{axis}{kind}" for axis in "xyz" for kind in ("position", "rotation")}


def load_bvh(path: str | Path, units: str = "auto", up_axis: str = "auto") -> MotionClip:
    path = Path(path)
    if units not in UNITS and units != "auto":
        raise GaitstackError(f"unknown units '{units}'", where="bvh units", choices=[*UNITS, "auto"], got=units)
    if up_axis not in ("y", "z", "auto"):
        raise GaitstackError(
            f"unknown up axis '{up_axis}'", where="bvh up_axis", choices=("y", "z", "auto"), got=up_axis
        )
    if not path.is_file():
        raise GaitstackError(f"BVH file '{path}' does not exist", where="clip")
    text = read_clip_text(path)  # UTF-8, else Latin-1 (exporters write Latin-1 names and comments)
    tokens_by_line = [line.split() for line in text.splitlines()]
    names, parents, offsets, channels = [], [], [], []
    stack: list[int] = []
    i = 0
    while i < len(tokens_by_line):
        tok = tokens_by_line[i]
        if not tok:
            i += 1
            continue
        head = tok[0].upper()
        if head in ("ROOT", "JOINT"):
            if (head == "ROOT") != (not names):
                raise GaitstackError(
                    "the hierarchy starts with one ROOT; JOINTs follow inside it"
                    if head == "JOINT"
                    else "a second ROOT (one skeleton per file)",
                    where=f"{path}:{i + 1}",
                )
            name = tok[1] if len(tok) > 1 else f"joint{len(names)}"
            if name in names:
                raise GaitstackError(
                    f"joint name '{name}' is used twice (first at the joint number {names.index(name)})",
                    where=f"{path}:{i + 1}",
                    fix="Give every ROOT and JOINT its own name",
                )
            names.append(name)
            parents.append(stack[-1] if stack else -1)
            offsets.append(np.zeros(3))
            channels.append([])
        elif head == "END":
            if not stack:
                raise GaitstackError("'End Site' outside any joint", where=f"{path}:{i + 1}")
            names.append(f"{names[stack[-1]]}_end")
            parents.append(stack[-1])
            offsets.append(np.zeros(3))
            channels.append([])
        elif head == "{":
            stack.append(len(names) - 1)
        elif head == "}":
            if not stack:
                raise GaitstackError(
                    "'}' closes nothing (unbalanced braces)",
                    where=f"{path}:{i + 1}",
                    fix="Each ROOT, JOINT and End Site block needs one { and one }",
                )
            stack.pop()
        elif head in ("OFFSET", "CHANNELS") and not names:
            raise GaitstackError(f"{tok[0]} before any ROOT or JOINT", where=f"{path}:{i + 1}")
        elif head == "OFFSET":
            try:
                offsets[-1] = np.array([float(v) for v in tok[1:4]])
                assert len(tok) == 4
            except (ValueError, AssertionError):
                raise GaitstackError(
                    f"OFFSET needs three numbers, got {' '.join(tok[1:])!r}", where=f"{path}:{i + 1}"
                ) from None
        elif head == "CHANNELS":
            try:
                count = int(tok[1])
            except (IndexError, ValueError):
                raise GaitstackError(
                    f"CHANNELS needs a count, got {' '.join(tok[1:])!r}", where=f"{path}:{i + 1}"
                ) from None
            if count != len(tok) - 2:
                raise GaitstackError(f"CHANNELS says {count} but lists {len(tok) - 2}", where=f"{path}:{i + 1}")
            unknown = [c for c in tok[2:] if c.lower() not in CHANNEL_NAMES]
            if unknown:
                raise GaitstackError(
                    f"unknown channel {unknown[0]!r}",
                    where=f"{path}:{i + 1}",
                    choices=sorted({c.capitalize() for c in CHANNEL_NAMES}),
                    got=unknown[0],
                )
            channels[-1] = tok[2:]
        elif head == "MOTION":
            break
        i += 1
    if stack:
        raise GaitstackError(
            f"{len(stack)} '{{' not closed before MOTION (unbalanced braces)",
            where=str(path),
            fix="Each ROOT, JOINT and End Site block needs one { and one }",
        )
    if not names:
        raise GaitstackError("no HIERARCHY found", where=str(path))
    try:
        n_frames = int(tokens_by_line[i + 1][-1])
        frame_time = float(tokens_by_line[i + 2][-1])
    except (IndexError, ValueError):
        raise GaitstackError("MOTION needs 'Frames: N' and 'Frame Time: dt'", where=f"{path}:{i + 1}") from None
    if not (np.isfinite(frame_time) and frame_time > 0):
        raise GaitstackError(
            f"Frame Time must be a positive number of seconds, got {frame_time}", where=f"{path}:{i + 3}"
        )
    if n_frames < 2:
        raise GaitstackError(f"Frames: {n_frames}; retargeting needs at least 2 frames", where=f"{path}:{i + 2}")
    rows = [r for r in tokens_by_line[i + 3 :] if r]
    n_channels = sum(len(c) for c in channels)
    for k, row in enumerate(rows):
        if len(row) != n_channels:
            raise GaitstackError(
                f"frame {k} has {len(row)} values but the hierarchy declares {n_channels} channels",
                where=f"{path}:{i + 4 + k}",
                fix="The CHANNELS lines and the motion data must agree",
            )
    if len(rows) != n_frames:
        raise GaitstackError(f"Frames says {n_frames} but {len(rows)} frame lines follow", where=str(path))
    try:
        data = np.array(rows, dtype=float)  # (T, n_channels)
    except ValueError:
        bad = next(k for k, r in enumerate(rows) if not all(_is_number(v) for v in r))
        raise GaitstackError(f"frame {bad} holds a value that is not a number", where=f"{path}:{i + 4 + bad}") from None
    if "auto" in (units, up_axis):
        found_units, found_up = rest_pose_conventions(names, parents, np.array(offsets), where=str(path))
        units = found_units if units == "auto" else units
        up_axis = found_up if up_axis == "auto" else up_axis
    scale = UNITS[units]
    t, j = len(data), len(names)
    local = np.zeros((t, j, 4))
    local[..., 0] = 1.0
    root_pos = np.tile(offsets[0] * scale, (t, 1))
    root_rot = np.tile([1.0, 0, 0, 0], (t, 1))
    col = 0
    for k, chans in enumerate(channels):
        rot_axes, rot_cols = "", []
        for c, name in enumerate(chans):
            lname = name.lower()
            if lname.endswith("position") and k == 0:
                root_pos[:, "xyz".index(lname[0])] = data[:, col + c] * scale
            elif lname.endswith("rotation"):
                rot_axes += lname[0].upper()
                rot_cols.append(col + c)
        if rot_axes:
            quat = rotation_to_wxyz(Rotation.from_euler(rot_axes, data[:, rot_cols], degrees=True), (t,))
            if k == 0:
                root_rot = quat
            else:
                local[:, k] = quat
        col += len(chans)
    offsets_m = np.array(offsets) * scale
    offsets_m[0] = 0.0
    if up_axis == "y":
        offsets_m = offsets_m @ Y_UP_TO_Z_UP.T
        root_pos = root_pos @ Y_UP_TO_Z_UP.T
        root_rot = _conjugate(root_rot, Y_UP_TO_Z_UP)
        local = _conjugate(local, Y_UP_TO_Z_UP)
    return MotionClip(
        1.0 / frame_time, Skeleton(tuple(names), tuple(parents), offsets_m), root_pos, root_rot, local, source=str(path)
    )


def rest_pose_conventions(
    names: list[str], parents: list[int], offsets: np.ndarray, where: str = "clip"
) -> tuple[str, str]:
    """(units, up axis) of a hierarchy in file units and axes, from its rest pose (see the module
    docstring); ("cm", "y") when the skeleton is not recognised."""
    from gaitstack_retarget.skeleton_roles import recognise

    try:
        roles = recognise(Skeleton(tuple(names), tuple(parents), offsets)).roles
    except GaitstackError:
        return "cm", "y"
    rest = np.zeros_like(offsets)
    for k, parent in enumerate(parents):
        rest[k] = offsets[k] + (rest[parent] if parent >= 0 else 0.0)
    at = {role: rest[names.index(joint)] for role, joint in roles.items()}
    up = at["neck"] - 0.5 * (at["left_ankle"] + at["right_ankle"])
    axis = int(np.argmax(np.abs(up)))
    if axis == 0 or up[axis] < 0:
        raise GaitstackError(
            f"the skeleton's rest pose stands along {'-' if up[axis] < 0 else '+'}{'xyz'[axis]} (neck above the "
            "ankles); only +y or +z up is read",
            where=where,
            fix="Re-export the clip Y up or Z up",
        )
    leg = np.linalg.norm(at["left_knee"] - at["left_hip"]) + np.linalg.norm(at["left_ankle"] - at["left_knee"])
    units = min(UNITS, key=lambda u: abs(np.log(max(leg * UNITS[u], 1e-9) / 0.85)))
    return units, "yz"[axis - 1]


def _is_number(value: str) -> bool:
    try:
        float(value)
    except ValueError:
        return False
    return True
