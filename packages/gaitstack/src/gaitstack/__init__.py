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

from typing import TYPE_CHECKING

from gaitstack.component_refs import ComponentRef, component_ref
from gaitstack.errors import GaitstackError, ManifestError, RegistryError, RobotModelError, nearest
from gaitstack.hookspecs import hookimpl
from gaitstack.params_errors import params_error
from gaitstack.specs import (
    ControllerSpec,
    FollowerSpec,
    GaitSpec,
    LocalizerSpec,
    NoParams,
    OptimizerSpec,
    Params,
    PerceptorSpec,
    PlannerSpec,
    RetargeterSpec,
    RewardMachineSpec,
    RewardTermSpec,
    RobotSpec,
    SchedulerSpec,
    SensorSpec,
    TaskSpec,
    TerrainSpec,
)

try:  # one version source: the distribution's metadata (pyproject.toml)
    from importlib.metadata import version as _version

    __version__ = _version("gaitstack")
except Exception:  # running from a source tree without an install
    __version__ = "0+unknown"

# The author API: what plugins (first- and third-party) import, all from ``gaitstack`` itself.
# Loaded on first access, so ``import gaitstack`` stays light (no MuJoCo, no plugin); the rest of
# the package (gaitstack.sim, gaitstack.world, gaitstack.cli, ...) is internal and may change.
_LAZY = {
    # running manifests
    "build": "gaitstack.api",
    "run": "gaitstack.api",
    "run_job": "gaitstack.api",
    "load_manifest": "gaitstack.api",
    "loads_manifest": "gaitstack.api",
    "Manifest": "gaitstack.manifest",
    "validate_manifest": "gaitstack.manifest",
    "Stack": "gaitstack.stack",
    "Sensor": "gaitstack.sensors.sensor",
    "SensorReading": "gaitstack.sensors.sensor",
    "RGBDCamera": "gaitstack.sensors.rgbd_camera",
    "RGBDCameraParams": "gaitstack.sensors.rgbd_camera",
    "gl_context_error": "gaitstack.sensors.offscreen_rgbd",
    "OffscreenRGBD": "gaitstack.sensors.offscreen_rgbd",
    "camera_quaternion": "gaitstack.sensors.rgbd_camera",
    "noisy_depth": "gaitstack.sensors.rgbd_camera",
    "NOISE_PROFILES": "gaitstack.sensors.rgbd_camera",
    "GridMap": "gaitstack.types",
    "InstanceMask": "gaitstack.types",
    "RunResult": "gaitstack.stack",
    # core types
    "RobotState": "gaitstack.types",
    "JointCommand": "gaitstack.types",
    "VelocityCommand": "gaitstack.types",
    "TerrainEstimate": "gaitstack.types",
    "Path": "gaitstack.types",
    "quat_to_matrix": "gaitstack.types",
    "quat_to_rpy": "gaitstack.types",
    "wrap_angle": "gaitstack.types",
    # component base classes and what they are given
    "Controller": "gaitstack.controller",
    "ControlContext": "gaitstack.controller",
    "Task": "gaitstack.task",
    "Job": "gaitstack.job",
    "JobContext": "gaitstack.job",
    "Terrain": "gaitstack.world.terrain",
    "add_static_box": "gaitstack.world.terrain",
    "add_heightfield": "gaitstack.world.terrain",
    "add_static_prism": "gaitstack.world.terrain",
    # robots and worlds
    "RobotDescription": "gaitstack.robot",
    "World": "gaitstack.world.builder",
    "build_world": "gaitstack.world.builder",
    "build_pinocchio_model": "gaitstack.pinocchio_model",
    "mujoco_to_pinocchio_q": "gaitstack.pinocchio_model",
    "check_robot_folder": "gaitstack.robot_check",
    # simulation
    "rollout": "gaitstack.sim.rollout",
    "RolloutResult": "gaitstack.sim.rollout",
    "Recording": "gaitstack.sim.recorder",
    "open_loop_controls": "gaitstack.sim.rollout",
    "batch_rollout": "gaitstack.sim.rollout",
    "steps_per_tick": "gaitstack.sim.run_loop",
    "PDServo": "gaitstack.sim.command_applier",
    # the registry and plugins
    "get_registry": "gaitstack.registry",
    "get_plugin_manager": "gaitstack.plugin_manager",
    # third-party data (GAITSTACK_DATA)
    "data_dir": "gaitstack.data_paths",
    "DATA_VARIABLE": "gaitstack.data_paths",
    # command line (lifecycle hook gaitstack_cli)
    "add_job_command": "gaitstack.cli",
    "parse_overrides": "gaitstack.cli",
    "console": "gaitstack.cli",
}

if TYPE_CHECKING:  # the lazy names, for type checkers and editors
    from gaitstack.api import build, load_manifest, loads_manifest, run, run_job
    from gaitstack.cli import add_job_command, console, parse_overrides
    from gaitstack.controller import ControlContext, Controller
    from gaitstack.data_paths import DATA_VARIABLE, data_dir
    from gaitstack.job import Job, JobContext
    from gaitstack.manifest import Manifest, validate_manifest
    from gaitstack.pinocchio_model import build_pinocchio_model, mujoco_to_pinocchio_q
    from gaitstack.plugin_manager import get_plugin_manager
    from gaitstack.registry import get_registry
    from gaitstack.robot import RobotDescription
    from gaitstack.robot_check import check_robot_folder
    from gaitstack.sensors.offscreen_rgbd import OffscreenRGBD, gl_context_error
    from gaitstack.sensors.rgbd_camera import (
        NOISE_PROFILES,
        RGBDCamera,
        RGBDCameraParams,
        camera_quaternion,
        noisy_depth,
    )
    from gaitstack.sensors.sensor import Sensor, SensorReading
    from gaitstack.sim.command_applier import PDServo
    from gaitstack.sim.recorder import Recording
    from gaitstack.sim.rollout import RolloutResult, batch_rollout, open_loop_controls, rollout
    from gaitstack.sim.run_loop import steps_per_tick
    from gaitstack.stack import RunResult, Stack
    from gaitstack.task import Task
    from gaitstack.types import (
        GridMap,
        InstanceMask,
        JointCommand,
        Path,
        RobotState,
        TerrainEstimate,
        VelocityCommand,
        quat_to_matrix,
        quat_to_rpy,
        wrap_angle,
    )
    from gaitstack.world.builder import World, build_world
    from gaitstack.world.terrain import Terrain, add_heightfield, add_static_box, add_static_prism

__all__ = sorted(
    [
        "ComponentRef",
        "ControllerSpec",
        "FollowerSpec",
        "GaitSpec",
        "GaitstackError",
        "ManifestError",
        "NoParams",
        "OptimizerSpec",
        "Params",
        "LocalizerSpec",
        "PerceptorSpec",
        "PlannerSpec",
        "RegistryError",
        "RetargeterSpec",
        "RewardMachineSpec",
        "RewardTermSpec",
        "RobotModelError",
        "RobotSpec",
        "SchedulerSpec",
        "SensorSpec",
        "TaskSpec",
        "TerrainSpec",
        "__version__",
        "component_ref",
        "hookimpl",
        "nearest",
        "params_error",
        *_LAZY,
    ]
)


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'gaitstack' has no attribute {name!r}")


def __dir__() -> list[str]:
    return __all__
