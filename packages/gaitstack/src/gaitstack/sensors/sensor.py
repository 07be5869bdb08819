"""The sensor interface."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

if TYPE_CHECKING:
    from gaitstack.robot import RobotDescription
    from gaitstack.world.builder import World

SensorReading = dict[str, np.ndarray]
"""One reading: named arrays (for a camera ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 [m],
``labels`` (H, W) int32 geom ids), plus ``t`` (a 0-d float array) [s], the simulation time it was taken."""


class Sensor(ABC):
    """A sensor: added to the model before it compiles, then read at ``rate_hz`` during a run.

    Life cycle: ``attach(spec, robot, rng)`` once while the world is built (add cameras or sites to
    the MjSpec), ``reset(world)`` once before the first tick (renderers, look-ups), ``read(world, data)``
    at every period, ``close()`` at the end.
    """

    rate_hz: float = 10.0
    record_hz: float = 1.0

    def attach(self, spec: mujoco.MjSpec, robot: RobotDescription, rng: np.random.Generator) -> None:  # noqa: B027
        """Add what the sensor needs to the model (default: nothing)."""

    def reset(self, world: World) -> None:  # noqa: B027
        """Prepare to read the compiled ``world`` (default: nothing)."""

    @abstractmethod
    def read(self, world: World, data: mujoco.MjData) -> SensorReading:
        """A reading of the current state."""

    def close(self) -> None:  # noqa: B027
        """Release renderers and buffers (default: nothing)."""

    def metrics(self) -> dict[str, Any]:
        """Sensor figures for metrics.json (default: none)."""
        return {}
