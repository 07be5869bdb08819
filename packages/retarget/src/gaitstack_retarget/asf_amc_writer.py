"""Write a clip as an Acclaim ASF skeleton and AMC motion: any bone names, bone axes and length unit.

The inverse of ``asf_amc_loader.load_asf_amc``. Acclaim describes bones, not joints: a bone starts
where its parent bone ends, so a clip joint ``j`` becomes the bone ``j`` that starts at ``j``; where
``j`` has one child ``c`` the bone runs to ``c`` (direction and length of ``c``'s offset), otherwise
it has length 0 and each child hangs off a fixed connector bone ``<c>_offset`` (no dof) along its
offset; the root's children hang off connectors too (Acclaim's ``lhipjoint`` is such a bone). A bone
with axis frame ``C`` (``axis ax ay az XYZ``, degrees) and motion ``M`` (``dof rx ry rz``, Euler
angles about the fixed axes) has the local rotation ``C M C^-1``, so the AMC line holds the angles
of ``M = C^-1 r_j C``. The clip is Z up; Acclaim files are Y up (``C^T p``, ``C^T R C`` with ``C``
the loader's Y-up to Z-up turn). Lengths in units of ``0.0254 / length_unit`` m (CMU's files:
``length 0.45``); angles in degrees.

Used to make test clips in the conventions of the CMU and HDM05 exports from clips the project can
read.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from gaitstack_retarget.deepmimic_loader import Y_UP_TO_Z_UP, _conjugate
from gaitstack_retarget.motion_clip import MotionClip, wxyz_to_rotation


def write_asf_amc(
    clip: MotionClip,
    asf_path: str | Path,
    amc_path: str | Path,
    *,
    names: dict[str, str] | None = None,
    axes: dict[str, tuple[float, float, float]] | None = None,
    length_unit: float = 0.45,
    header_comment: str = "",
    encoding: str = "utf-8",
) -> tuple[Path, Path]:
    """Write ``clip`` to ``asf_path`` and ``amc_path``; ``names`` renames joints (old -> new bone
    names), ``axes`` {new bone name: (ax, ay, az) [deg]} gives bones an axis frame (default none),
    ``header_comment`` goes into the ASF's ``:documentation``."""
    asf_path, amc_path = Path(asf_path), Path(amc_path)
    sk = clip.skeleton
    rename = names or {}
    bone_axes = axes or {}
    to_file = Y_UP_TO_Z_UP.T
    meters = 0.0254 / length_unit
    offsets = sk.offsets @ to_file.T / meters  # (J, 3) file units, Y up
    root_pos = clip.root_pos @ to_file.T / meters
    root_rot = wxyz_to_rotation(_conjugate(clip.root_rot, to_file))
    local = _conjugate(clip.local_rot, to_file)
    children: dict[int, list[int]] = {k: [] for k in range(len(sk.names))}
    for k, parent in enumerate(sk.parents):
        if parent >= 0:
            children[parent].append(k)
    bones: list[dict] = []  # name, parent bone, direction, length, dof joint index (None: fixed)
    for k in range(len(sk.names)):  # parents come before children
        parent = sk.parents[k]
        name = rename.get(sk.names[k], sk.names[k])
        if parent < 0:
            continue
        parent_bone = "root" if sk.parents[parent] < 0 else rename.get(sk.names[parent], sk.names[parent])
        if sk.parents[parent] < 0 or len(children[parent]) > 1:  # hangs off a connector along its offset
            if np.linalg.norm(offsets[k]) > 1e-12:
                bones.append(dict(name=f"{name}_offset", parent=parent_bone, vector=offsets[k], joint=None))
                parent_bone = f"{name}_offset"
        one_child = children[k][0] if len(children[k]) == 1 else None
        vector = offsets[one_child] if one_child is not None else np.zeros(3)
        bones.append(dict(name=name, parent=parent_bone, vector=vector, joint=k))
    lines = [":version 1.10", ":name gaitstack", ":units", "  mass 1.0", f"  length {length_unit}", "  angle deg"]
    lines += [":documentation", f"  {header_comment}" if header_comment else "  written by gaitstack-retarget"]
    lines += [":root", "  order TX TY TZ RX RY RZ", "  axis XYZ", "  position 0 0 0", "  orientation 0 0 0"]
    lines.append(":bonedata")
    for i, bone in enumerate(bones, start=1):
        length = float(np.linalg.norm(bone["vector"]))
        direction = bone["vector"] / length if length > 1e-12 else np.array([0.0, 1.0, 0.0])
        ax = bone_axes.get(bone["name"], (0.0, 0.0, 0.0))
        lines += ["  begin", f"    id {i}", f"    name {bone['name']}"]
        lines.append(f"    direction {' '.join(f'{v:.9f}' for v in direction)}")
        lines += [f"    length {length:.9f}", f"    axis {ax[0]:.6f} {ax[1]:.6f} {ax[2]:.6f} XYZ"]
        if bone["joint"] is not None:
            lines += [
                "    dof rx ry rz",
                "    limits (-180.0 180.0)",
                "           (-180.0 180.0)",
                "           (-180.0 180.0)",
            ]
        lines.append("  end")
    lines += [":hierarchy", "  begin"]
    kids: dict[str, list[str]] = {}
    for bone in bones:
        kids.setdefault(bone["parent"], []).append(bone["name"])
    lines += [f"    {parent} {' '.join(names_)}" for parent, names_ in kids.items()]
    lines.append("  end")
    asf_path.write_text("\n".join(lines) + "\n", encoding=encoding)
    # motion: M = C^-1 r C per bone with a dof, as extrinsic xyz angles (the loader's from_euler("xyz"))
    motion = {}
    for bone in bones:
        if bone["joint"] is not None:
            c = Rotation.from_euler("xyz", bone_axes.get(bone["name"], (0.0, 0.0, 0.0)), degrees=True)
            m = c.inv() * wxyz_to_rotation(local[:, bone["joint"]]) * c
            motion[bone["name"]] = m.as_euler("xyz", degrees=True).reshape(clip.n_frames, 3)
    root_angles = root_rot.as_euler("xyz", degrees=True).reshape(clip.n_frames, 3)
    out = [":FULLY-SPECIFIED", ":DEGREES"]
    for f in range(clip.n_frames):
        out.append(str(f + 1))
        out.append("root " + " ".join(f"{v:.6f}" for v in (*root_pos[f], *root_angles[f])))
        out += [f"{name} " + " ".join(f"{v:.6f}" for v in values[f]) for name, values in motion.items()]
    amc_path.write_text("\n".join(out) + "\n", encoding=encoding)
    return asf_path, amc_path
