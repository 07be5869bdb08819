"""A box standing on the ground (an obstacle or a platform)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
from pydantic import Field, PositiveFloat

from gaitstack.world.terrain import SurfaceParams, Terrain, add_static_box


class BoxParams(SurfaceParams):
    position: tuple[float, float] = Field((2.0, 0.0), description="centre (x, y) [m]")
    size: tuple[PositiveFloat, PositiveFloat, PositiveFloat] = Field(
        (0.4, 0.4, 0.3), description="full size (length x, width y, height z) [m], each positive"
    )
    yaw: float = Field(0.0, description="rotation about z [deg]")
    z_bottom: float = Field(0.0, description="height of the box's bottom face [m]")


class BoxObstacle(Terrain):
    """Box of full size ``size`` centred at ``position``, bottom at ``z_bottom``."""

    name = "box"

    def __init__(self, params: BoxParams) -> None:
        if any(s <= 0 for s in params.size):
            from gaitstack.errors import GaitstackError

            raise GaitstackError(f"box size must be positive, got {params.size}", where="terrain box.size")
        self.params = params

    def add_to(self, spec: mujoco.MjSpec, rng: np.random.Generator, prefix: str) -> None:
        p = self.params
        lx, ly, lz = p.size
        add_static_box(
            spec,
            f"{prefix}box",
            (p.position[0], p.position[1], p.z_bottom + lz / 2),
            (lx / 2, ly / 2, lz / 2),
            p.friction,
            yaw=math.radians(p.yaw),
            rgba=(0.7, 0.45, 0.3, 1.0),
        )

    def height_at(self, x: float, y: float) -> float:
        p = self.params
        yaw = math.radians(p.yaw)
        dx, dy = x - p.position[0], y - p.position[1]
        u = math.cos(yaw) * dx + math.sin(yaw) * dy
        v = -math.sin(yaw) * dx + math.cos(yaw) * dy
        if abs(u) <= p.size[0] / 2 and abs(v) <= p.size[1] / 2:
            return p.z_bottom + p.size[2]
        return -np.inf
