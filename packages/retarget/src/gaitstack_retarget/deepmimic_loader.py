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
from pathlib import Path

import numpy as np
from gaitstack import GaitstackError
from scipy.spatial.transform import Rotation

from gaitstack_retarget.motion_clip import MotionClip, Skeleton, rotation_to_wxyz, wxyz_to_rotation

Y_UP_TO_Z_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def _conjugate(q_wxyz: np.ndarray, c: np.ndarray) -> np.ndarray:
    """C R C^T for quaternions (..., 4)."""
    shape = q_wxyz.shape[:-1]
    r = wxyz_to_rotation(q_wxyz)
    cr = Rotation.from_matrix(c)
    return rotation_to_wxyz(cr * r * cr.inv(), shape)


def load_character(path: Path) -> tuple[Skeleton, list[str]]:
    try:
        joints = json.loads(Path(path).read_text())["Skeleton"]["Joints"]
    except (FileNotFoundError, KeyError, json.JSONDecodeError) as exc:
        raise GaitstackError(
            f"cannot read a DeepMimic character: {type(exc).__name__}: {exc}", where=str(path)
        ) from None
    joints = sorted(joints, key=lambda j: j["ID"])
    names = tuple(j["Name"] for j in joints)
    parents = tuple(int(j["Parent"]) for j in joints)
    offsets = np.array([[j["AttachX"], j["AttachY"], j["AttachZ"]] for j in joints]) @ Y_UP_TO_Z_UP.T
    return Skeleton(names, parents, offsets), [j["Type"] for j in joints]


def load_deepmimic(motion_path: str | Path, character_path: str | Path | None = None) -> MotionClip:
    motion_path = Path(motion_path)
    character_path = Path(character_path) if character_path else motion_path.parent / "humanoid3d_character.txt"
    if not motion_path.is_file():
        raise GaitstackError(f"motion file '{motion_path}' does not exist", where="clip")
    skeleton, types = load_character(character_path)
    try:
        frames = np.asarray(json.loads(motion_path.read_text())["Frames"], dtype=float)
    except (KeyError, ValueError, json.JSONDecodeError) as exc:
        raise GaitstackError(f"not a DeepMimic motion: {type(exc).__name__}: {exc}", where=str(motion_path)) from None
    widths = {"none": 0, "spherical": 4, "revolute": 1, "fixed": 0}
    expected = 1 + 7 + sum(widths[t] for t in types[1:])
    if frames.ndim != 2 or frames.shape[1] != expected:
        raise GaitstackError(
            f"frames have {frames.shape[-1]} values, the character needs {expected}", where=str(motion_path)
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
