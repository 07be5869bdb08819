"""The controller interface and the context a controller is reset with."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from gaitstack.robot import RobotDescription
from gaitstack.types import JointCommand, RobotState, VelocityCommand
from gaitstack.world.builder import RobotIndices, World


@dataclass(frozen=True)
class ControlContext:
    """What a controller may know about the system it drives.

    Attributes
    ----------
    robot: the robot folder's description (poses, gains, limits, joint groups)
    world: the compiled world (model, terrain, ground height lookup)
    physics_dt: physics step [s]
    control_dt: control period [s]; ``compute`` is called once per period
    seed: the manifest's seed; :meth:`rng` derives every component's generator from it
    sensors: the latest reading of each sensor by its id (``[[sensors]]`` in the manifest), updated by
        the run loop at each sensor's rate before ``compute``; empty without sensors
    """

    robot: RobotDescription
    world: World
    physics_dt: float
    control_dt: float
    seed: int = 0
    sensors: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)

    def rng(self, stream: str) -> np.random.Generator:
        """An independent generator for one consumer (``"task"``, ``"planner"``, ``"controller"``,
        a sensor's name), derived from the manifest seed: the same manifest and seed give the same
        draws, and two streams never share one. ``SeedSequence([seed, crc32(stream)])``."""
        import zlib

        return np.random.default_rng(np.random.SeedSequence([self.seed, zlib.crc32(stream.encode())]))

    @property
    def model(self) -> mujoco.MjModel:
        return self.world.model

    @property
    def indices(self) -> RobotIndices:
        return self.world.indices


class Controller(ABC):
    """Turns the sensed state and a velocity command into a joint command, once per control tick."""

    def reset(self, context: ControlContext, state: RobotState) -> None:
        """Called once before the first tick."""

    @abstractmethod
    def compute(self, state: RobotState, command: VelocityCommand) -> JointCommand:
        """The joint command to hold until the next tick."""

    def signals(self) -> dict[str, Any]:
        """Controller-internal signals to record this tick (scalars or small arrays)."""
        return {}

    def metrics(self) -> dict[str, Any]:
        """Controller figures for metrics.json (solve counts, fallbacks, ...)."""
        return {}

    def write_plots(self, recording: Any, run_dir: Path) -> dict[str, Path]:
        """Controller-specific plots into the run folder; returns {name: path}."""
        return {}
