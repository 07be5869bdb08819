"""Heightfield terrain: seeded rough ground, or waves along x and y."""

from __future__ import annotations

from functools import cached_property
from typing import Literal

import mujoco
import numpy as np
from pydantic import Field, PositiveFloat

from gaitstack.world.terrain import SurfaceParams, Terrain, add_heightfield


class HeightfieldParams(SurfaceParams):
    mode: Literal["rough", "waves"] = Field("rough", description="'rough': smoothed noise; 'waves': sines")
    center: tuple[float, float] = Field((0.0, 0.0), description="centre (x, y) of the patch [m]")
    size: tuple[PositiveFloat, PositiveFloat] = Field((8.0, 8.0), description="patch size along x and y [m]")
    resolution: float = Field(0.04, gt=0.001, description="grid spacing [m]")
    amplitude: float = Field(0.03, ge=0, description="rough: noise std; waves: amplitude A of each sine [m]")
    wavelength_x: float = Field(1.0, gt=0, description="waves: wavelength along x [m]")
    wavelength_y: float = Field(1.0, gt=0, description="waves: wavelength along y [m]")
    smoothing: float = Field(1.5, ge=0, description="rough: Gaussian smoothing std [grid cells]")


class Heightfield(Terrain):
    """A MuJoCo heightfield patch whose lowest point lies at z = 0.

    waves: ``h(x, y) = A sin(2 pi x / lx) + A sin(2 pi y / ly) + 2A``  (so h in [0, 4A]) [m]
    rough: ``h = g * n - min(g * n)``, n ~ N(0, 1) per cell drawn from the run's RNG, g a Gaussian
    smoothing, rescaled to standard deviation ``amplitude``.
    """

    name = "heightfield"

    def __init__(self, params: HeightfieldParams) -> None:
        self.params = params
        self._heights: np.ndarray | None = None  # (nrow, ncol) [m], row i at y_i, column j at x_j

    @cached_property
    def _grid(self) -> tuple[np.ndarray, np.ndarray]:
        p = self.params
        ncol = max(int(round(p.size[0] / p.resolution)) + 1, 2)
        nrow = max(int(round(p.size[1] / p.resolution)) + 1, 2)
        xs = p.center[0] + np.linspace(-p.size[0] / 2, p.size[0] / 2, ncol)  # (ncol,)
        ys = p.center[1] + np.linspace(-p.size[1] / 2, p.size[1] / 2, nrow)  # (nrow,)
        return xs, ys

    def heights(self, rng: np.random.Generator) -> np.ndarray:
        """Surface heights (nrow, ncol) [m]; computed once, so height_at matches the model."""
        if self._heights is not None:
            return self._heights
        p = self.params
        xs, ys = self._grid
        if p.mode == "waves":
            h = (
                p.amplitude
                * (np.sin(2 * np.pi * xs / p.wavelength_x)[None, :] + np.sin(2 * np.pi * ys / p.wavelength_y)[:, None])
                + 2 * p.amplitude
            )
        else:
            noise = rng.standard_normal((len(ys), len(xs)))
            from scipy.ndimage import gaussian_filter  # here: scipy.ndimage costs 0.4 s at import

            smooth = gaussian_filter(noise, p.smoothing) if p.smoothing > 0 else noise
            std = smooth.std()
            h = smooth * (p.amplitude / std if std > 0 else 0.0)
            h = h - h.min()
        self._heights = h
        from scipy.interpolate import RegularGridInterpolator

        # bilinear, as MuJoCo's heightfield surface is piecewise planar over the same grid
        self._interp = RegularGridInterpolator((ys, xs), h)
        return h

    def add_to(self, spec: mujoco.MjSpec, rng: np.random.Generator, prefix: str) -> None:
        p = self.params
        add_heightfield(spec, f"{prefix}hfield", self.heights(rng), p.size, p.center, p.friction)

    def height_at(self, x: float, y: float) -> float:
        if self._heights is None:
            return -np.inf
        xs, ys = self._grid
        if not (xs[0] <= x <= xs[-1] and ys[0] <= y <= ys[-1]):
            return -np.inf
        return float(self._interp((y, x)))
