"""The terrain interface every terrain component implements."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import mujoco
import numpy as np
from pydantic import Field

from gaitstack.specs import Params

TERRAIN_PRIORITY = 1
"""Terrain geoms outrank robot geoms (priority 0), so the terrain's friction is the contact's."""

TERRAIN_RGBA = (0.55, 0.6, 0.65, 1.0)


class SurfaceParams(Params):
    """Contact properties shared by terrain features."""

    friction: float = Field(1.0, gt=0, description="sliding (Coulomb) friction coefficient mu [-]")


class Terrain(ABC):
    """A terrain feature. ``add_to`` adds static geoms to the world body of a spec.

    ``height_at`` returns the surface height [m] at world (x, y), or ``-inf`` where the feature
    is absent; the world's height is the maximum over its features.
    """

    name: str = "terrain"

    @abstractmethod
    def add_to(self, spec: mujoco.MjSpec, rng: np.random.Generator, prefix: str) -> None:
        """Add this feature's geoms (and assets) to ``spec``; names start with ``prefix``."""

    def height_at(self, x: float, y: float) -> float:
        return -math.inf

    def heights_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """``height_at`` of many points, x and y (N,) [m] -> (N,) [m]: a loop here; a feature whose heights
        come from one vectorised lookup (a heightfield) overrides it (batched environments call it every step)."""
        return np.array([self.height_at(float(u), float(v)) for u, v in zip(x, y, strict=True)], dtype=float)


TERRAIN_GEOM_DEFAULTS = dict(contype=1, conaffinity=1, condim=3, margin=0.0, gap=0.0, group=0)
"""Set on every terrain geom: geoms added to a spec inherit the robot MJCF's main default class,
which may switch collisions off (robots often use conaffinity=0 to skip self-collision)."""


def friction_triple(mu: float) -> list[float]:
    """MuJoCo geom friction (sliding, torsional, rolling) for a sliding coefficient ``mu``."""
    return [float(mu), 0.005, 0.0001]


def add_static_box(
    spec: mujoco.MjSpec,
    name: str,
    center: tuple[float, float, float],
    half_size: tuple[float, float, float],
    mu: float,
    yaw: float = 0.0,
    pitch: float = 0.0,
    rgba: tuple[float, float, float, float] = TERRAIN_RGBA,
) -> None:
    """A box geom fixed to the world, rotated by ``pitch`` about y then ``yaw`` about z [rad]."""
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    quat = [cy * cp, -sy * sp, cy * sp, sy * cp]  # q_z(yaw) * q_y(pitch), (w, x, y, z)
    spec.worldbody.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=list(center),
        quat=quat,
        size=list(half_size),
        friction=friction_triple(mu),
        priority=TERRAIN_PRIORITY,
        rgba=list(rgba),
        **TERRAIN_GEOM_DEFAULTS,
    )


def add_heightfield(
    spec: mujoco.MjSpec,
    name: str,
    heights: np.ndarray,
    size: tuple[float, float],
    center: tuple[float, float],
    mu: float,
    rgba: tuple[float, float, float, float] = (0.5, 0.55, 0.45, 1.0),
    base: float = 0.0,
) -> None:
    """A heightfield geom fixed to the world: ``heights`` (nrow, ncol) [m] above ``base`` [m] (lowest point 0),
    rows along y and columns along x over ``size`` (x, y) [m] centred on ``center`` (x, y) [m]."""
    top = float(heights.max()) or 1e-6
    nrow, ncol = heights.shape
    spec.add_hfield(
        name=name,
        size=[size[0] / 2, size[1] / 2, top, 0.1],
        nrow=nrow,
        ncol=ncol,
        userdata=(heights / top).ravel().tolist(),
    )
    spec.worldbody.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_HFIELD,
        hfieldname=name,
        pos=[center[0], center[1], base],
        friction=friction_triple(mu),
        priority=TERRAIN_PRIORITY,
        **TERRAIN_GEOM_DEFAULTS,
        rgba=list(rgba),
    )


def add_static_prism(
    spec: mujoco.MjSpec,
    name: str,
    top: np.ndarray,
    base_z: float,
    mu: float,
    rgba: tuple[float, float, float, float] = TERRAIN_RGBA,
) -> None:
    """A convex prism fixed to the world: the polygon ``top`` (N, 3) [m] (a convex polygon in xy, counter-clockwise
    or clockwise, its points on one plane) over vertical walls down to z = ``base_z`` [m]. MuJoCo collides a mesh by
    its convex hull, so the prism is exact; an inclined box's end face would lean out over its neighbour's ground."""
    top = np.asarray(top, dtype=float)
    bottom = top.copy()
    bottom[:, 2] = base_z
    spec.add_mesh(name=name, uservert=np.concatenate([top, bottom]).ravel().tolist())
    spec.worldbody.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_MESH,
        meshname=name,
        friction=friction_triple(mu),
        priority=TERRAIN_PRIORITY,
        rgba=list(rgba),
        **TERRAIN_GEOM_DEFAULTS,
    )
