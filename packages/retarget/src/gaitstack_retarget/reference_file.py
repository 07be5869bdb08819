"""The retargeted reference: a documented, pickle-free ``.npz`` and its validating loader.

Arrays (T frames, n joints in robot.toml order):

=================  ==========  =====================================================
``format``         ()          ``"gaitstack-reference/1"``
``robot``          ()          robot name
``fps``            ()          frame rate [1/s]
``joint_names``    (n,)        robot joints
``root_pos``       (T, 3)      pelvis position, world [m]
``root_quat``      (T, 4)      pelvis orientation (w, x, y, z)
``q``              (T, n)      joint positions [rad]
``root_lin_vel``   (T, 3)      finite differences of root_pos [m/s]
``root_ang_vel``   (T, 3)      world angular velocity from consecutive quaternions [rad/s]
``qd``             (T, n)      finite differences of q [rad/s]
``foot_contact``   (T, 2)      stance flags (left, right) from the source
``metrics_json``   ()          the metrics block, JSON text
``root_ground``    (T,)        optional: ground height under the pelvis [m] (references derived
                               on an incline, ``--slope``); contacts then come from ``foot_contact``
=================  ==========  =====================================================

The built-in ``joint-replay`` controller reads ``joint_names``, ``q`` and ``fps`` from it directly.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from gaitstack import GaitstackError

from gaitstack_retarget.motion_clip import wxyz_to_rotation
from gaitstack_retarget.retarget_pipeline import RetargetResult

FORMAT = "gaitstack-reference/1"


def save_reference(result: RetargetResult, robot: str, path: Path | str) -> Path:
    path = Path(path)
    dt = 1.0 / result.fps
    rot = wxyz_to_rotation(result.root_quat)
    rel = rot[1:] * rot[:-1].inv()
    ang = rel.as_rotvec() / dt  # (T-1, 3) world
    ang = np.vstack([ang, ang[-1:]]) if len(ang) else np.zeros((1, 3))
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(
        path,
        format=np.array(FORMAT),
        robot=np.array(robot),
        fps=np.array(result.fps),
        joint_names=np.array(result.joint_names),
        root_pos=result.root_pos,
        root_quat=result.root_quat,
        q=result.q,
        root_lin_vel=np.gradient(result.root_pos, dt, axis=0),
        root_ang_vel=ang,
        qd=np.gradient(result.q, dt, axis=0),
        foot_contact=result.foot_contact,
        metrics_json=np.array(json.dumps(result.metrics, default=float)),
        **({"root_ground": result.root_ground} if result.root_ground is not None else {}),
    )
    return path


@dataclass(frozen=True)
class Reference:
    robot: str
    fps: float
    joint_names: tuple[str, ...]
    root_pos: np.ndarray
    root_quat: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    root_lin_vel: np.ndarray
    root_ang_vel: np.ndarray
    foot_contact: np.ndarray
    metrics: dict


def load_reference(path: Path | str) -> Reference:
    path = Path(path)
    if not path.is_file():
        raise GaitstackError(f"reference file '{path}' does not exist", where="reference")
    try:
        f = np.load(path, allow_pickle=False)
    except Exception as exc:
        raise GaitstackError(f"not an .npz reference: {exc}", where=str(path)) from None
    required = (
        "format",
        "robot",
        "fps",
        "joint_names",
        "root_pos",
        "root_quat",
        "q",
        "qd",
        "root_lin_vel",
        "root_ang_vel",
        "foot_contact",
        "metrics_json",
    )
    missing = [k for k in required if k not in f.files]
    if missing:
        raise GaitstackError(f"reference lacks arrays {missing}", where=str(path), choices=required)
    if str(f["format"]) != FORMAT:
        raise GaitstackError(f"unknown reference format '{f['format']}'", where=str(path), fix=f"Expected {FORMAT}")
    t, n = f["q"].shape
    shapes = {
        "root_pos": (t, 3),
        "root_quat": (t, 4),
        "qd": (t, n),
        "root_lin_vel": (t, 3),
        "root_ang_vel": (t, 3),
        "foot_contact": (t, 2),
        "joint_names": (n,),
    }
    for key, shape in shapes.items():
        if f[key].shape != shape:
            raise GaitstackError(f"'{key}' has shape {f[key].shape}, expected {shape}", where=str(path))
    for key in ("root_pos", "root_quat", "q", "qd"):
        if not np.all(np.isfinite(f[key])):
            raise GaitstackError(f"'{key}' holds NaN or inf", where=str(path))
    if not np.allclose(np.linalg.norm(f["root_quat"], axis=1), 1.0, atol=1e-6):
        raise GaitstackError("root_quat rows are not unit quaternions", where=str(path))
    return Reference(
        str(f["robot"]),
        float(f["fps"]),
        tuple(str(s) for s in f["joint_names"]),
        f["root_pos"],
        f["root_quat"],
        f["q"],
        f["qd"],
        f["root_lin_vel"],
        f["root_ang_vel"],
        f["foot_contact"],
        json.loads(str(f["metrics_json"])),
    )
