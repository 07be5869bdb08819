"""A ramp: flat run-in, an incline of a given angle, then a plateau at the top."""

from __future__ import annotations

import math
from typing import Literal

import mujoco
import numpy as np
from pydantic import Field

from gaitstack.world.terrain import SurfaceParams, Terrain, add_static_box


class SlopeParams(SurfaceParams):
    angle: float = Field(10.0, gt=-60, lt=60, description="inclination [deg]; negative goes down")
    start_x: float = Field(1.0, description="x where the incline begins [m]")
    length: float = Field(3.0, gt=0, description="horizontal length of the incline [m]")
    plateau: float = Field(2.0, ge=0, description="length of the flat top (or bottom) after it [m]")
    width: float = Field(3.0, gt=0, description="extent along y, centred on y = 0 [m]")
    thickness: float = Field(0.2, gt=0, description="slab thickness [m]")
    direction: Literal["up", "down"] = Field("up", description="'down' mirrors the ramp: it starts raised")


class Slope(Terrain):
    """Incline of ``angle`` degrees from ``start_x`` over ``length`` m.

    ``up``: the surface is ``h(x) = clip(x - start_x, 0, length) * tan(angle)`` up to the plateau end.
    ``down``: a raised platform of height ``length * tan(angle)`` from ``start_x - plateau`` to
    ``start_x`` descends to 0 at ``start_x + length``.
    """

    name = "slope"

    def __init__(self, params: SlopeParams) -> None:
        self.params = params

    @property
    def rise(self) -> float:
        return self.params.length * math.tan(math.radians(abs(self.params.angle)))

    def add_to(self, spec: mujoco.MjSpec, rng: np.random.Generator, prefix: str) -> None:
        p = self.params
        theta = math.radians(abs(p.angle))
        half_w = p.width / 2
        slant = p.length / math.cos(theta)
        up = p.direction == "up"
        # the incline slab: its top face passes through (start_x, 0) and (start_x + length, rise)
        mid_x = p.start_x + p.length / 2
        mid_z = self.rise / 2
        nx, nz = -math.sin(theta), math.cos(theta)  # top-face normal of a slab pitched up along +x
        if not up:
            nx = -nx
        center = (mid_x - nx * p.thickness / 2, 0.0, mid_z - nz * p.thickness / 2)
        pitch = -theta if up else theta
        add_static_box(spec, f"{prefix}incline", center, (slant / 2, half_w, p.thickness / 2), p.friction, pitch=pitch)
        if p.plateau > 0:
            if up:
                x0, x1 = p.start_x + p.length, p.start_x + p.length + p.plateau
            else:
                x0, x1 = p.start_x - p.plateau, p.start_x
            top = self.rise
            add_static_box(
                spec,
                f"{prefix}plateau",
                ((x0 + x1) / 2, 0.0, top / 2),
                ((x1 - x0) / 2, half_w, top / 2),
                p.friction,
            )

    def height_at(self, x: float, y: float) -> float:
        p = self.params
        if abs(y) > p.width / 2:
            return -np.inf
        slope = math.tan(math.radians(abs(p.angle)))
        if p.direction == "up":
            if x < p.start_x or x > p.start_x + p.length + p.plateau:
                return -np.inf
            return min(x - p.start_x, p.length) * slope
        if x < p.start_x - p.plateau or x > p.start_x + p.length:
            return -np.inf
        return (p.length - max(x - p.start_x, 0.0)) * slope
