"""The gait library: a trained primitive is a folder that manifests load by name.

Folder ``<library>/<name>/`` (what running a primitive needs, nothing else: no optimiser state,
no pickles)::

    primitive.json     robot, gait, reward machine, observation spec, action spec (joint names,
                       q_default, action scale, PD gains), control and physics periods, the
                       observation normaliser, how it was trained (manifest, command, lineage)
    policy.onnx        the deterministic policy: normalised observation -> action in [-1, 1]
                       (the normaliser is inside the graph: input is the raw observation)

A training run's own copy (``<out>/library/<name>/``) also holds ``train.toml`` and the learning
curve; ``gaitstack primitives add RUN --library DIR`` promotes the two files above into a library.
The torch weights, optimiser and normaliser of a training live in its training state
(:mod:`.training_state`), from which a fine-tune (``init_from``) starts.

Search order for a name: ``GAITSTACK_PRIMITIVE_PATH`` (folders separated by ``os.pathsep``), then
the library shipped in this package.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from gaitstack import GaitstackError

PACKAGE_LIBRARY = Path(__file__).parent / "library"


def library_dirs() -> list[Path]:
    extra = [Path(p) for p in os.environ.get("GAITSTACK_PRIMITIVE_PATH", "").split(os.pathsep) if p]
    return [*extra, PACKAGE_LIBRARY]


def available() -> list[str]:
    names = []
    for d in library_dirs():
        if d.is_dir():
            names += sorted(p.name for p in d.iterdir() if (p / "primitive.json").is_file())
    return names


@dataclass(frozen=True)
class Primitive:
    folder: Path
    meta: dict[str, Any]

    @property
    def name(self) -> str:
        return self.meta["name"]

    @property
    def onnx_path(self) -> Path:
        return self.folder / "policy.onnx"

    def env_params(self, **overrides: Any):
        """``LocomotionEnvParams`` in which the policy acts as it did in training: robot, reward
        machine, PD gains, action range, physics and control periods, heading hold (the rest,
        e.g. ``commands`` or ``init_noise``, from ``overrides`` or the defaults)."""
        from gaitstack_primitives.env_params import LocomotionEnvParams

        meta, act = self.meta, self.meta["action"]
        rm, heading = meta.get("reward_machine"), meta.get("heading") or {}
        values: dict[str, Any] = {
            "robot": meta["robot"],
            "reward_machine": rm["name"] if rm else None,
            "kp": list(act["kp"]),
            "kd": list(act["kd"]),
            "action_scale": act["scale"],
            "heading_gain": heading.get("gain", 0.0),
            "heading_rate_limit": heading.get("rate_limit", 1.0),
            "physics_dt": meta["physics_dt"],
            "control_dt": meta["control_dt"],
        }
        if rm:
            values["min_dwell"] = rm["min_dwell"]
        if meta.get("height_scan"):
            values["height_scan"] = meta["height_scan"]
        ref = meta.get("reference")
        if ref:
            values["reference"] = ref["source"]
            values["observation"] = meta["observation"].get("layout", "locomotion")
            values["base_quat_frame"] = meta["observation"].get("quat_frame", "world")
            values["imitation"] = {
                "residual": ref["residual"],
                "cadence_exponent": ref["cadence_exponent"],
                "rate_range": tuple(ref["rate_range"]),
                "stride_exponent": ref.get("stride_exponent", 0.0),  # primitives before it: the clip's stride
                "stride_range": tuple(ref.get("stride_range", (0.5, 1.2))),
                "stride_joints": tuple(ref.get("stride_joints", ())),
            }
        return LocomotionEnvParams(**(values | overrides))

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """Raw observations (..., D) -> the normalised float32 input of the SB3 policy (the ONNX graph
        does this itself)."""
        norm = self.meta["normalizer"]
        scaled = (obs - np.asarray(norm["mean"])) / np.sqrt(np.asarray(norm["var"]) + norm["epsilon"])
        return np.clip(scaled, -norm["clip"], norm["clip"]).astype(np.float32)


REQUIRED_KEYS = {
    "name": str,
    "robot": str,
    "observation": dict,
    "action": dict,
    "control_dt": float,
    "physics_dt": float,
    "normalizer": dict,
}


class _NonFinite(ValueError):
    pass


def _refuse_non_finite(constant: str) -> float:
    """json's hook for NaN, Infinity and -Infinity, which Python's json reads but JSON does not allow."""
    raise _NonFinite(constant)


def read_primitive_json(path: Path, where: str = "controller.params.name") -> dict[str, Any]:
    """primitive.json, checked: readable UTF-8 JSON, an object with the keys and types the controller
    reads; anything else is a GaitstackError naming the file."""
    fix = "Export the primitive again with `gaitstack train` / `gaitstack primitives add`"
    try:
        meta = json.loads(path.read_bytes().decode("utf-8"), parse_constant=_refuse_non_finite)
    except _NonFinite as exc:
        raise GaitstackError(f"'{path}' holds {exc} (a non-finite number)", where=where, fix=fix) from None
    except UnicodeDecodeError as exc:
        raise GaitstackError(
            f"'{path}' is not UTF-8 text ({exc.reason} at byte {exc.start})", where=where, fix=fix
        ) from None
    except json.JSONDecodeError as exc:
        raise GaitstackError(
            f"'{path}' is not valid JSON: {exc.msg} at line {exc.lineno}, column {exc.colno}", where=where, fix=fix
        ) from None
    if not isinstance(meta, dict):
        raise GaitstackError(f"'{path}' holds a JSON {type(meta).__name__}, expected an object", where=where, fix=fix)
    for key, kind in REQUIRED_KEYS.items():
        value = meta.get(key)
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, kind):
            raise GaitstackError(
                f"'{path}': key '{key}' is {'missing' if key not in meta else type(value).__name__}, "
                f"expected {kind.__name__}",
                where=where,
                choices=list(REQUIRED_KEYS),
                fix=fix,
            )
    for key in ("control_dt", "physics_dt"):
        if not meta[key] > 0:
            raise GaitstackError(f"'{path}': {key} is {meta[key]}; it must be positive", where=where, fix=fix)
    for key in ("joint_names", "q_default", "scale", "kp", "kd"):
        if key not in meta["action"]:
            raise GaitstackError(f"'{path}': action.{key} is missing", where=where, fix=fix)
    return meta


def find_primitive(name_or_path: str, where: str = "controller.params.name") -> Primitive:
    path = Path(name_or_path)
    candidates = [path] if (path / "primitive.json").is_file() else [d / name_or_path for d in library_dirs()]
    for folder in candidates:
        if (folder / "primitive.json").is_file():
            return Primitive(folder, read_primitive_json(folder / "primitive.json", where))
    raise GaitstackError(
        f"no trained primitive '{name_or_path}' in the gait library",
        where=where,
        choices=available(),
        got=name_or_path,
        fix="Train it with `gaitstack train MANIFEST`, or add its folder to GAITSTACK_PRIMITIVE_PATH",
    )
