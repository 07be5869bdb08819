"""Acclaim ASF (skeleton) and AMC (motion) files.

ASF: ``:units`` (length factor: metres = value / length * 0.0254, angles deg or rad), ``:root``
(order of the root's TX..RZ channels, its ``axis``), ``:bonedata`` (per bone: ``direction`` — a unit
vector in the global frame at rest —, ``length``, ``axis ax ay az ORDER`` and ``dof``), and
``:hierarchy``. AMC: a frame number line, then ``bone v1 v2 ...`` lines.

A bone's motion M (its dof angles, composed in dof order about the fixed axes) acts in the bone's
axis frame C: its local rotation is ``C M C^-1``. Joints of the clip are the bones' start points
(the root, then each bone where its parent ends) plus one ``<bone>_end`` per leaf bone. Acclaim data
is Y up: turned Z up like every clip.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from gaitstack import GaitstackError
from scipy.spatial.transform import Rotation

from gaitstack_retarget.clip_text import read_clip_text
from gaitstack_retarget.deepmimic_loader import Y_UP_TO_Z_UP, _conjugate
from gaitstack_retarget.motion_clip import MotionClip, Skeleton, rotation_to_wxyz


def _sections(text: str) -> dict[str, list[tuple[int, list[str]]]]:
    """``{section: [(line number, tokens), ...]}``; line numbers count from 1."""
    out: dict[str, list[tuple[int, list[str]]]] = {}
    current = None
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#")[0].strip()
        if not line:
            continue
        if line.startswith(":"):
            parts = line.split()
            current = parts[0][1:].lower()
            out.setdefault(current, [])
            if len(parts) > 1:
                out[current].append((number, parts[1:]))
        elif current is not None:
            out[current].append((number, line.split()))
    return out


def _numbers(tokens: list[str], count: int, where: str, what: str) -> list[float]:
    """``count`` finite numbers from ``tokens``, or an error naming the file's line and what was expected."""
    try:
        values = [float(v) for v in tokens[:count]]
    except ValueError:
        values = []
    if len(values) != count or not all(np.isfinite(values)):
        raise GaitstackError(
            f"{what} expects {count} finite number(s), got {' '.join(tokens[: count + 2]) or 'nothing'}",
            where=where,
            fix="Fix that line of the file (Acclaim ASF/AMC: space-separated numbers)",
        )
    return values


def load_asf_amc(asf_path: str | Path, amc_path: str | Path, fps: float = 120.0) -> MotionClip:
    asf_path, amc_path = Path(asf_path), Path(amc_path)
    for p in (asf_path, amc_path):
        if not p.is_file():
            raise GaitstackError(f"file '{p}' does not exist", where="clip")
    sec = _sections(read_clip_text(asf_path))
    units = {r[0].lower(): (n, r[1]) for n, r in sec.get("units", []) if len(r) >= 2}
    length_line, length_text = units.get("length", (0, "1.0"))
    (length_unit,) = _numbers([length_text], 1, f"{asf_path}:{length_line}", ":units length")
    if length_unit <= 0:
        raise GaitstackError(f":units length is {length_unit}; it must be positive", where=f"{asf_path}:{length_line}")
    meters = 0.0254 / length_unit
    degrees = units.get("angle", (0, "deg"))[1].lower().startswith("deg")
    root_order = ["TX", "TY", "TZ", "RX", "RY", "RZ"]
    root_axis, root_orientation = "XYZ", [0.0, 0.0, 0.0]
    for n, r in sec.get("root", []):
        if r[0].lower() == "order":
            root_order = [v.upper() for v in r[1:]]
        elif r[0].lower() == "axis":
            root_axis = r[1].upper()
        elif r[0].lower() == "orientation":
            root_orientation = _numbers(r[1:], 3, f"{asf_path}:{n}", ":root orientation")
    bones: dict[str, dict] = {}
    current: dict | None = None
    for n, r in sec.get("bonedata", []):
        where = f"{asf_path}:{n}"
        key = r[0].lower()
        if key == "begin":
            current = {"dof": [], "axis": np.zeros(3), "order": "XYZ", "direction": np.zeros(3), "length": 0.0}
        elif key == "end" and current is not None:
            if "name" not in current:
                raise GaitstackError("a bone's begin ... end block has no 'name' line", where=where)
            bones[current["name"]] = current
            current = None
        elif current is not None:
            if key == "name":
                if len(r) < 2:
                    raise GaitstackError("'name' needs the bone's name", where=where)
                current["name"] = r[1]
            elif key == "direction":
                current["direction"] = np.array(_numbers(r[1:], 3, where, "direction"))
            elif key == "length":
                current["length"] = _numbers(r[1:], 1, where, "length")[0] * meters
            elif key == "axis":
                current["axis"] = np.array(_numbers(r[1:], 3, where, "axis"))
                current["order"] = r[4].upper() if len(r) > 4 else "XYZ"
            elif key == "dof":
                current["dof"] = [v.lower() for v in r[1:]]
    parent_of: dict[str, str] = {}
    for _n, r in sec.get("hierarchy", []):
        if r[0].lower() in ("begin", "end"):
            continue
        for child in r[1:]:
            parent_of[child] = r[0]
    missing = [b for b in parent_of if b not in bones]
    if missing:
        raise GaitstackError(f"the hierarchy names bones without bonedata: {missing}", where=str(asf_path))
    # joints: root, bones in hierarchy (breadth-first) order, end sites of leaves
    order: list[str] = []
    frontier = ["root"]
    while frontier:
        name = frontier.pop(0)
        order.append(name)
        frontier += [c for c, p in parent_of.items() if p == name]
    children = {p for p in parent_of.values()}
    names = list(order) + [f"{b}_end" for b in order[1:] if b not in children]
    index = {n: i for i, n in enumerate(names)}
    parents, offsets = [], []
    for n in names:
        if n == "root":
            parents.append(-1)
            offsets.append(np.zeros(3))
        elif n.endswith("_end") and n[:-4] in bones:
            b = bones[n[:-4]]
            parents.append(index[n[:-4]])
            offsets.append(b["direction"] * b["length"])
        else:
            p = parent_of[n]
            parents.append(index[p])
            offsets.append(bones[p]["direction"] * bones[p]["length"] if p != "root" else np.zeros(3))
    # motion
    frames: list[dict[str, list[float]]] = []
    for k, raw in enumerate(read_clip_text(amc_path).splitlines()):
        line = raw.strip()
        if not line or line.startswith("#") or line.startswith(":"):
            continue
        parts = line.split()
        if len(parts) == 1 and parts[0].isdigit():
            frames.append({})
            continue
        if not frames:
            raise GaitstackError("motion data before the first frame number", where=f"{amc_path}:{k + 1}")
        name = parts[0]
        if name != "root" and name not in bones:
            raise GaitstackError(
                f"AMC names bone '{name}' that the ASF lacks",
                where=f"{amc_path}:{k + 1}",
                choices=list(bones),
                got=name,
            )
        expected = len(root_order) if name == "root" else len(bones[name]["dof"])
        if len(parts) - 1 != expected:
            raise GaitstackError(
                f"bone '{name}' has {len(parts) - 1} values, its dof needs {expected}", where=f"{amc_path}:{k + 1}"
            )
        frames[-1][name] = _numbers(parts[1:], expected, f"{amc_path}:{k + 1}", f"bone '{name}'")
    t, j = len(frames), len(names)
    if t == 0:
        raise GaitstackError("no frames in the AMC file", where=str(amc_path))
    local = np.zeros((t, j, 4))
    local[..., 0] = 1.0
    root_pos = np.zeros((t, 3))
    root_rot = np.tile([1.0, 0, 0, 0], (t, 1))
    c_root = Rotation.from_euler(root_axis.lower(), root_orientation, degrees=degrees)  # the root's axis frame
    for f, frame in enumerate(frames):
        values = dict(zip(root_order, frame.get("root", [0.0] * len(root_order))))
        root_pos[f] = [values.get("TX", 0.0) * meters, values.get("TY", 0.0) * meters, values.get("TZ", 0.0) * meters]
        axes = "".join(k[1].lower() for k in root_order if k.startswith("R"))
        angles = [values[k] for k in root_order if k.startswith("R")]
        if axes:
            m = Rotation.from_euler(axes, angles, degrees=degrees)
            root_rot[f] = rotation_to_wxyz(c_root * m * c_root.inv(), (1,))[0]
        for name, vals in frame.items():
            if name == "root":
                continue
            b = bones[name]
            rot_dofs = [(d[1], v) for d, v in zip(b["dof"], vals) if d.startswith("r")]
            if not rot_dofs:
                continue
            m = Rotation.from_euler("".join(a for a, _ in rot_dofs), [v for _, v in rot_dofs], degrees=degrees)
            c = Rotation.from_euler(b["order"].lower(), b["axis"], degrees=degrees)
            local[f, index[name]] = rotation_to_wxyz(c * m * c.inv(), (1,))[0]
    offsets_z = np.array(offsets) @ Y_UP_TO_Z_UP.T
    return MotionClip(
        fps,
        Skeleton(tuple(names), tuple(parents), offsets_z),
        root_pos @ Y_UP_TO_Z_UP.T,
        _conjugate(root_rot, Y_UP_TO_Z_UP),
        _conjugate(local, Y_UP_TO_Z_UP),
        source=str(amc_path),
    )
