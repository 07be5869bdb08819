"""A staircase of equal steps, up or down, along +x."""

from __future__ import annotations

from functools import cached_property
from typing import Literal

import mujoco
import numpy as np
from pydantic import Field

from gaitstack.world.terrain import SurfaceParams, Terrain, add_static_box


class StairsParams(SurfaceParams):
    step_height: float = Field(0.05, gt=0, le=0.5, description="riser height [m]")
    step_depth: float = Field(0.3, gt=0, description="tread depth along x [m]")
    count: int = Field(5, ge=1, le=200, description="number of steps")
    start_x: float = Field(1.0, description="x of the first riser [m]")
    width: float = Field(2.0, gt=0, description="extent along y, centred on y = 0 [m]")
    landing: float = Field(1.5, ge=0, description="flat landing at the top [m]")
    direction: Literal["up", "down"] = Field("up", description="'down': start on the top landing")


class Stairs(Terrain):
    """``count`` steps of ``step_height`` x ``step_depth``.

    ``up``: step i (0-based) covers ``[start_x + i d, start_x + (i + 1) d]`` at height ``(i + 1) h``,
    then the landing at ``count h``. ``down``: a landing at ``count h`` ends at ``start_x``, where
    the steps descend to 0.
    """

    name = "stairs"

    def __init__(self, params: StairsParams) -> None:
        self.params = params

    @cached_property
    def _blocks(self) -> list[tuple[float, float, float]]:
        """(x0, x1, top height) of every solid block [m]."""
        p = self.params
        h, d, n = p.step_height, p.step_depth, p.count
        if p.direction == "up":
            blocks = [(p.start_x + i * d, p.start_x + (i + 1) * d, (i + 1) * h) for i in range(n)]
            if p.landing > 0:
                blocks.append((p.start_x + n * d, p.start_x + n * d + p.landing, n * h))
        else:
            blocks = [(p.start_x - p.landing, p.start_x, n * h)] if p.landing > 0 else []
            blocks += [(p.start_x + i * d, p.start_x + (i + 1) * d, (n - 1 - i) * h) for i in range(n - 1)]
        return blocks

    def add_to(self, spec: mujoco.MjSpec, rng: np.random.Generator, prefix: str) -> None:
        half_w = self.params.width / 2
        for i, (x0, x1, top) in enumerate(self._blocks):
            add_static_box(
                spec,
                f"{prefix}step{i}",
                ((x0 + x1) / 2, 0.0, top / 2),
                ((x1 - x0) / 2, half_w, top / 2),
                self.params.friction,
            )

    def height_at(self, x: float, y: float) -> float:
        if abs(y) > self.params.width / 2:
            return -np.inf
        for x0, x1, top in self._blocks:
            if x0 <= x <= x1:
                return top
        return -np.inf
