"""The gait library: a trained primitive is a folder that manifests load by name.

Folder ``<library>/<name>/``::

    primitive.json     robot, gait, reward machine, observation spec, action spec (joint names,
                       q_default, action scale, PD gains), control and physics periods, the
                       observation normaliser, how it was trained, evaluation figures
    policy.onnx        the deterministic policy: normalised observation -> action in [-1, 1]
                       (the normaliser is inside the graph: input is the raw observation)
    policy.zip         the stable-baselines3 PPO model (resume, fine-tune)
    vecnormalize.pkl   SB3's observation / reward normaliser
    train.toml         the manifest that trained it (``gaitstack train train.toml`` reproduces it)
    learning_curve.png, learning_curve.csv, eval.json

Search order for a name: ``GAITSTACK_PRIMITIVE_PATH`` (folders separated by ``os.pathsep``), then
the library shipped in this package.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gaitstack.errors import GaitstackError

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


def find_primitive(name_or_path: str, where: str = "controller.params.name") -> Primitive:
    path = Path(name_or_path)
    candidates = [path] if (path / "primitive.json").is_file() else [d / name_or_path for d in library_dirs()]
    for folder in candidates:
        if (folder / "primitive.json").is_file():
            return Primitive(folder, json.loads((folder / "primitive.json").read_text()))
    raise GaitstackError(f"no trained primitive '{name_or_path}' in the gait library", where=where,
                         choices=available(), got=name_or_path,
                         fix="Train it with `gaitstack train MANIFEST`, or add its folder to GAITSTACK_PRIMITIVE_PATH")
