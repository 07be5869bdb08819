"""Fall detection from the base pose: too low above the terrain, or tilted too far."""

from __future__ import annotations

import numpy as np

from gaitstack.types import RobotState
from gaitstack.world.builder import World


class FallDetector:
    """Fallen when ``base_z - ground(x, y) < min_base_height`` or the body z axis is more than
    ``max_tilt`` [rad] from world z (thresholds from robot.toml ``[fall]``)."""

    def __init__(self, world: World) -> None:
        self._world = world
        self.min_height = world.robot.config.fall.min_base_height
        self.cos_max_tilt = float(np.cos(world.robot.config.fall.max_tilt))
        self.reason: str | None = None

    def fallen(self, state: RobotState) -> bool:
        x, y, z = state.base_pos.tolist()
        w, qx, qy, _ = state.base_quat.tolist()
        up_z = 1.0 - 2.0 * (qx * qx + qy * qy)  # world z component of the body z axis
        if up_z < self.cos_max_tilt:
            self.reason = f"tilt {np.degrees(np.arccos(np.clip(up_z, -1, 1))):.0f} deg at t={state.t:.2f} s"
            return True
        height = z - self._world.ground_height(x, y)
        if height < self.min_height:
            self.reason = f"base height {height:.3f} m at t={state.t:.2f} s"
            return True
        return False
