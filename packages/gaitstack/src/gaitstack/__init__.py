"""gaitstack: a plugin-based toolkit for legged-robot locomotion in MuJoCo.

``import gaitstack`` is light: it loads no plugin and no MuJoCo model. Entry points are loaded on
first use of the registry. The Python API mirrors the CLI::

    import gaitstack
    result = gaitstack.run("integration/manifests/quickstart.toml", write=False)
    print(result.metrics["fell"], result.metrics["mean_abs_error"])
"""

from __future__ import annotations

import os

# Offscreen rendering on machines without a display; a user's own choice wins.
os.environ.setdefault("MUJOCO_GL", "egl")

from gaitstack.errors import GaitstackError, ManifestError, RegistryError, RobotModelError
from gaitstack.hookspecs import hookimpl
from gaitstack.specs import (
    ControllerSpec,
    FollowerSpec,
    GaitSpec,
    NoParams,
    OptimizerSpec,
    Params,
    PlannerSpec,
    RetargeterSpec,
    RewardMachineSpec,
    RewardTermSpec,
    RobotSpec,
    TaskSpec,
    TerrainSpec,
)

__version__ = "0.1.0"

__all__ = [
    "ControllerSpec",
    "FollowerSpec",
    "GaitSpec",
    "GaitstackError",
    "ManifestError",
    "NoParams",
    "OptimizerSpec",
    "Params",
    "PlannerSpec",
    "RegistryError",
    "RetargeterSpec",
    "RewardMachineSpec",
    "RewardTermSpec",
    "RobotModelError",
    "RobotSpec",
    "TaskSpec",
    "TerrainSpec",
    "__version__",
    "build",
    "hookimpl",
    "load_manifest",
    "loads_manifest",
    "run",
]

_LAZY = {
    "build": "gaitstack.api",
    "run": "gaitstack.api",
    "load_manifest": "gaitstack.api",
    "loads_manifest": "gaitstack.api",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'gaitstack' has no attribute {name!r}")
