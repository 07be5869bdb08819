"""The task interface: it gives the command, may end the run, and decides success."""

from __future__ import annotations

from abc import ABC, abstractmethod
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from gaitstack.types import RobotState, VelocityCommand

if TYPE_CHECKING:
    from gaitstack.controller import ControlContext
    from gaitstack.sim.recorder import Recording


class Task(ABC):
    """A task drives one run.

    Attributes
    ----------
    duration: maximum simulated time [s]
    """

    duration: float = 10.0

    def reset(self, context: ControlContext, state: RobotState) -> None:
        """Called once before the first tick."""

    @abstractmethod
    def command(self, state: RobotState) -> VelocityCommand:
        """The velocity command for this tick."""

    def done(self, state: RobotState) -> bool:
        """True ends the run early (goal reached)."""
        return False

    def disturbance(self, state: RobotState) -> np.ndarray | None:
        """A world-frame wrench (6,) [N, N m] on the robot's base for this tick (pushes), or None."""
        return None

    def error_mask(self, recording: Recording) -> np.ndarray:
        """Ticks (T,) bool that count in the velocity-tracking error metrics; default all."""
        return np.ones(recording.n, dtype=bool)

    def write_plots(self, recording: Recording, run_dir: Path) -> dict[str, Path]:
        """Task-specific plots into the run folder; returns {name: path}."""
        return {}

    @abstractmethod
    def evaluate(self, recording: Recording, fell: bool, metrics: dict[str, Any]) -> dict[str, Any]:
        """Task metrics; must contain ``success`` (bool). ``metrics`` holds the core's figures."""
