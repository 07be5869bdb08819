"""DeepMimic motion files (JSON ``Frames``) with their character file, converted to Z up.

Character: ``Skeleton.Joints`` with ``Parent``, ``Attach{X,Y,Z}`` [m] and ``Type`` (none, spherical,
revolute about z, fixed). Motion frame (44 numbers for humanoid3d): duration [s], root position
(3), root quaternion (w, x, y, z), then for each non-root joint in ID order a quaternion (spherical)
or an angle [rad] (revolute), fixed joints taking none. DeepMimic is Y up, x forward, z right; the
conversion C (x, y, z) -> (x, -z, y) is applied to positions and offsets and by conjugation
C R C^T to every rotation, so the skeleton keeps its meaning in the Z-up frame.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
from gaitstack import GaitstackError
from scipy.spatial.transform import Rotation

from gaitstack_retarget.clip_text import read_clip_text
from gaitstack_retarget.motion_clip import MotionClip, Skeleton, rotation_to_wxyz, wxyz_to_rotation

_FRAME_ROW = re.compile(r"^[\s\[]*\[\s*[-+.\dNnIi]")  # a line that opens a frame: "[0.0333, ..." (NaN, Infinity too)

Y_UP_TO_Z_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def _conjugate(q_wxyz: np.ndarray, c: np.ndarray) -> np.ndarray:
    """C R C^T for quaternions (..., 4)."""
    shape = q_wxyz.shape[:-1]
    r = wxyz_to_rotation(q_wxyz)
    cr = Rotation.from_matrix(c)
    return rotation_to_wxyz(cr * r * cr.inv(), shape)


def load_character(path: Path) -> tuple[Skeleton, list[str]]:
    try:
        joints = json.loads(read_clip_text(path))["Skeleton"]["Joints"]
    except (FileNotFoundError, KeyError, json.JSONDecodeError) as exc:
        raise GaitstackError(
            f"cannot read a DeepMimic character: {type(exc).__name__}: {exc}", where=str(path)
        ) from None
    except TypeError:
        raise GaitstackError("a DeepMimic character is an object with Skeleton.Joints", where=str(path)) from None
    keys = ("ID", "Name", "Type", "Parent", "AttachX", "AttachY", "AttachZ")
    for k, joint in enumerate(joints if isinstance(joints, list) else [None]):
        if not isinstance(joint, dict) or any(key not in joint for key in keys):
            raise GaitstackError(f"joint {k} of the character lacks some of {', '.join(keys)}", where=str(path))
    joints = sorted(joints, key=lambda j: j["ID"])
    names = tuple(j["Name"] for j in joints)
    parents = tuple(int(j["Parent"]) for j in joints)
    for k, parent in enumerate(parents):
        if not -1 <= parent < k:
            raise GaitstackError(
                f"joint '{names[k]}' has parent {parent}; a parent is an earlier joint's ID (or -1 for the root)",
                where=str(path),
            )
    widths = ("none", "spherical", "revolute", "fixed")
    for j in joints:
        if j["Type"] not in widths:
            raise GaitstackError(
                f"joint '{j['Name']}' has type {j['Type']!r}", where=str(path), choices=widths, got=j["Type"]
            )
    offsets = np.array([[j["AttachX"], j["AttachY"], j["AttachZ"]] for j in joints], dtype=float) @ Y_UP_TO_Z_UP.T
    return Skeleton(names, parents, offsets), [j["Type"] for j in joints]


def _frame_line(text: str, frame: int) -> int:
    """Line number (from 1) where frame ``frame`` starts, assuming DeepMimic's one frame per line
    after ``"Frames"``; the ``"Frames"`` line itself when the layout differs."""
    lines = text.splitlines()
    start = next((i for i, line in enumerate(lines) if '"Frames"' in line), 0)
    rows = [i for i in range(start, len(lines)) if _FRAME_ROW.match(lines[i])]
    return (rows[frame] if frame < len(rows) else start) + 1


def _frames(text: str, path: Path) -> np.ndarray:
    """(T, K) frame values of a DeepMimic motion's text, checked: an object with a ``Frames`` list of
    equally long rows of finite numbers."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise GaitstackError(
            f"not valid JSON: {exc.msg}", where=f"{path}:{exc.lineno}", fix="A DeepMimic motion is a JSON object"
        ) from None
    if not isinstance(data, dict) or not isinstance(data.get("Frames"), list):
        raise GaitstackError(
            f"a DeepMimic motion is an object with a 'Frames' list; this file holds {type(data).__name__}"
            + (f" with keys {sorted(data)}" if isinstance(data, dict) else ""),
            where=str(path),
            fix='{"Loop": "wrap", "Frames": [[duration, root x, y, z, qw, qx, qy, qz, ...], ...]}',
        )
    rows = data["Frames"]
    if not rows:
        raise GaitstackError("the motion has no frames ('Frames' is empty)", where=str(path))
    for k, row in enumerate(rows):
        if not isinstance(row, list) or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in row):
            raise GaitstackError(f"frame {k} is not a list of numbers", where=f"{path}:{_frame_line(text, k)}")
        if len(row) != len(rows[0]):
            raise GaitstackError(
                f"frame {k} has {len(row)} values, frame 0 has {len(rows[0])}", where=f"{path}:{_frame_line(text, k)}"
            )
    frames = np.asarray(rows, dtype=float).reshape(len(rows), -1)
    finite = np.isfinite(frames).all(axis=1)
    if not finite.all():
        bad = int(np.argmin(finite))
        raise GaitstackError(
            f"frame {bad} holds NaN or inf", where=f"{path}:{_frame_line(text, bad)}", fix="Clean or crop that frame"
        )
    return frames


def load_deepmimic(motion_path: str | Path, character_path: str | Path | None = None) -> MotionClip:
    motion_path = Path(motion_path)
    character_path = Path(character_path) if character_path else motion_path.parent / "humanoid3d_character.txt"
    if not motion_path.is_file():
        raise GaitstackError(f"motion file '{motion_path}' does not exist", where="clip")
    skeleton, types = load_character(character_path)
    text = read_clip_text(motion_path)
    frames = _frames(text, motion_path)
    widths = {"none": 0, "spherical": 4, "revolute": 1, "fixed": 0}
    expected = 1 + 7 + sum(widths[t] for t in types[1:])
    if frames.shape[1] != expected:
        raise GaitstackError(
            f"frames have {frames.shape[1]} values, the character needs {expected}",
            where=f"{motion_path}:{_frame_line(text, 0)}",
            fix="Pair the motion with its own character file (--skeleton)",
        )
    quaternion_columns = [4] + [
        8 + sum(widths[t] for t in types[1:k]) for k in range(1, len(types)) if types[k] == "spherical"
    ]
    for column in quaternion_columns:
        norms = np.linalg.norm(frames[:, column : column + 4], axis=1)
        if np.any(norms < 1e-9):
            bad = int(np.argmax(norms < 1e-9))
            raise GaitstackError(
                f"frame {bad} holds a zero quaternion (values {column}-{column + 3})",
                where=f"{motion_path}:{_frame_line(text, bad)}",
                fix="Every rotation must be a unit quaternion (w, x, y, z)",
            )
    durations = frames[:-1, 0]  # DeepMimic's last frame lasts 0 s (it ends the clip)
    if not (np.all(durations > 0) and frames[-1, 0] >= 0):
        bad = int(np.argmax(~(durations > 0))) if not np.all(durations > 0) else len(frames) - 1
        raise GaitstackError(
            f"frame {bad} lasts {frames[bad, 0]} s; every frame's duration (its first value) must be positive"
            " (the last may be 0)",
            where=f"{motion_path}:{_frame_line(text, bad)}",
        )
    t = len(frames)
    local = np.zeros((t, len(types), 4))
    local[..., 0] = 1.0
    col = 8
    for k, kind in enumerate(types):
        if k == 0:
            continue
        if kind == "spherical":
            q = frames[:, col : col + 4]
            local[:, k] = q / np.linalg.norm(q, axis=1, keepdims=True)
        elif kind == "revolute":
            angle = frames[:, col]
            local[:, k] = np.stack([np.cos(angle / 2), 0 * angle, 0 * angle, np.sin(angle / 2)], axis=1)  # about z
        col += widths[kind]
    root_q = frames[:, 4:8] / np.linalg.norm(frames[:, 4:8], axis=1, keepdims=True)
    dt = float(np.median(frames[:, 0]))
    return MotionClip(
        fps=1.0 / dt,
        skeleton=skeleton,
        root_pos=frames[:, 1:4] @ Y_UP_TO_Z_UP.T,
        root_rot=_conjugate(root_q, Y_UP_TO_Z_UP),
        local_rot=_conjugate(local, Y_UP_TO_Z_UP),
        source=str(motion_path),
    )
