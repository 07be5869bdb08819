"""Flat ground: an infinite-looking plane at z = 0."""

from __future__ import annotations

import mujoco
import numpy as np
from pydantic import Field

from gaitstack.world.terrain import (
    TERRAIN_GEOM_DEFAULTS,
    TERRAIN_PRIORITY,
    SurfaceParams,
    Terrain,
    friction_triple,
)


class FlatParams(SurfaceParams):
    half_extent: float = Field(50.0, gt=0, description="half side of the ground plane [m]")


class FlatGround(Terrain):
    """Ground plane at z = 0 with sliding friction ``friction``, checkered for video."""

    name = "flat"

    def __init__(self, params: FlatParams) -> None:
        self.params = params

    def add_to(self, spec: mujoco.MjSpec, rng: np.random.Generator, prefix: str) -> None:
        texture = spec.add_texture(
            name=f"{prefix}grid",
            type=mujoco.mjtTexture.mjTEXTURE_2D,
            builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
            width=512,
            height=512,
            rgb1=[0.35, 0.45, 0.55],
            rgb2=[0.5, 0.6, 0.7],
        )
        material = spec.add_material(name=f"{prefix}grid", texrepeat=[2, 2], texuniform=True, reflectance=0.05)
        material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = texture.name
        half = self.params.half_extent
        spec.worldbody.add_geom(
            name=f"{prefix}plane",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[half, half, 0.05],
            friction=friction_triple(self.params.friction),
            priority=TERRAIN_PRIORITY,
            **TERRAIN_GEOM_DEFAULTS,
            material=material.name,
        )

    def height_at(self, x: float, y: float) -> float:
        half = self.params.half_extent
        return 0.0 if abs(x) <= half and abs(y) <= half else -np.inf
