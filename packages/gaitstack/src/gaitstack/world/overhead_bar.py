"""An overhead bar across the way: a narrow passage the robot must duck under."""

from __future__ import annotations

import mujoco
import numpy as np
from pydantic import Field

from gaitstack.world.terrain import SurfaceParams, Terrain, add_static_box


class OverheadBarParams(SurfaceParams):
    x: float = Field(2.0, description="x of the bar's centre [m]")
    clearance: float = Field(0.25, gt=0, description="height of the bar's underside above z = 0 [m]")
    depth: float = Field(0.3, gt=0, description="bar extent along x [m]")
    thickness: float = Field(0.05, gt=0, description="bar extent along z [m]")
    width: float = Field(2.0, gt=0, description="bar extent along y, centred on y = 0 [m]")


class OverheadBar(Terrain):
    """A static bar whose underside is ``clearance`` m above the ground. It carries no weight and
    adds no ground height (``height_at`` is -inf), so it never lifts the robot's spawn height."""

    name = "overhead-bar"

    def __init__(self, params: OverheadBarParams) -> None:
        self.params = params

    def add_to(self, spec: mujoco.MjSpec, rng: np.random.Generator, prefix: str) -> None:
        p = self.params
        add_static_box(
            spec,
            f"{prefix}bar",
            (p.x, 0.0, p.clearance + p.thickness / 2),
            (p.depth / 2, p.width / 2, p.thickness / 2),
            p.friction,
            rgba=(0.8, 0.2, 0.2, 1.0),
        )
