"""Write a clip as a BVH file: any joint names, rotation order, units and up axis.

The inverse of ``bvh_loader.load_bvh``: the hierarchy from the skeleton (joints named
``<parent>_end`` become ``End Site`` blocks), the root with three position and three rotation
channels, every other joint three rotation channels in ``order`` (intrinsic, degrees: ``ZXY`` is
``R = Rz Rx Ry``). The clip is Z-up; a Y-up file gets ``C^T p`` and ``C^T R C`` with ``C`` the
loader's Y-up to Z-up turn. Lengths are written in ``units`` (``m``, ``cm`` or ``inch``).

Used to make test clips in the conventions of other exporters from clips the project can read, and
by users to hand a retargeting source to other tools.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitstack_retarget.bvh_loader import UNITS
from gaitstack_retarget.deepmimic_loader import Y_UP_TO_Z_UP, _conjugate
from gaitstack_retarget.motion_clip import MotionClip, wxyz_to_rotation


def write_bvh(
    clip: MotionClip,
    path: str | Path,
    *,
    order: str = "ZXY",
    units: str = "cm",
    up_axis: str = "y",
    names: dict[str, str] | None = None,
    header_comment: str = "",
    encoding: str = "utf-8",
) -> Path:
    """Write ``clip`` to ``path``; ``names`` renames joints (old -> new); ``header_comment`` goes
    on a line before the hierarchy (some exporters write one; readers skip it)."""
    path = Path(path)
    sk = clip.skeleton
    rename = names or {}
    scale = 1.0 / UNITS[units]
    offsets = sk.offsets.copy()
    root_pos, root_rot, local = clip.root_pos, clip.root_rot, clip.local_rot
    if up_axis == "y":
        to_file = Y_UP_TO_Z_UP.T
        offsets = offsets @ to_file.T
        root_pos = root_pos @ to_file.T
        root_rot = _conjugate(root_rot, to_file)
        local = _conjugate(local, to_file)
    children: dict[int, list[int]] = {k: [] for k in range(len(sk.names))}
    for k, parent in enumerate(sk.parents):
        if parent >= 0:
            children[parent].append(k)
    lines = [header_comment] if header_comment else []
    lines.append("HIERARCHY")
    channel_joints: list[int] = []

    def block(k: int, depth: int) -> None:
        pad = "  " * depth
        name = sk.names[k]
        if k > 0 and name.endswith("_end") and not children[k]:
            lines.append(f"{pad}End Site")
            lines.append(f"{pad}{{")
            lines.append(f"{pad}  OFFSET {' '.join(f'{v * scale:.6f}' for v in offsets[k])}")
            lines.append(f"{pad}}}")
            return
        lines.append(f"{pad}{'ROOT' if k == 0 else 'JOINT'} {rename.get(name, name)}")
        lines.append(f"{pad}{{")
        lines.append(f"{pad}  OFFSET {' '.join(f'{v * scale:.6f}' for v in (offsets[k] if k else np.zeros(3)))}")
        rotations = " ".join(f"{a}rotation" for a in order)
        if k == 0:
            lines.append(f"{pad}  CHANNELS 6 Xposition Yposition Zposition {rotations}")
        else:
            lines.append(f"{pad}  CHANNELS 3 {rotations}")
        channel_joints.append(k)
        for c in children[k]:
            block(c, depth + 1)
        lines.append(f"{pad}}}")

    block(0, 0)
    columns = [root_pos * scale]
    for k in channel_joints:
        rot = root_rot if k == 0 else local[:, k]
        columns.append(wxyz_to_rotation(rot).as_euler(order, degrees=True).reshape(clip.n_frames, 3))
    data = np.concatenate(columns, axis=1)
    lines += ["MOTION", f"Frames: {clip.n_frames}", f"Frame Time: {1.0 / clip.fps:.8f}"]
    lines += [" ".join(f"{v:.6f}" for v in row) for row in data]
    path.write_text("\n".join(lines) + "\n", encoding=encoding)
    return path
