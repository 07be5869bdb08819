"""``curriculum-grid``: a grid of terrain tiles in difficulty levels, for a terrain curriculum.

Rows along x are levels ``l = 0 .. L-1`` (difficulty ``d = l / (L - 1)``), columns along y are
terrain types; every tile is ``tile`` m square with a flat ``platform`` in its centre where the
robots start, and the terrain rising or falling from the platform's edge outwards (legged_gym's
pyramids: at a distance ``r`` from the centre, Chebyshev, ``s = max(r - platform / 2, 0)``):

=============  =============================================================  =================
type           height h(s) [m]                                                 hardest (d = 1)
=============  =============================================================  =================
flat           0                                                               -
rough          smoothed noise of std ``d max_rough / 2``, lowest point 0        5 cm peak-peak
slope-up       ``tan(theta) s``  (the robot climbs away from the centre)        20 deg
slope-down     ``tan(theta) (s_max - s)``  (the centre is the top)             20 deg
stairs-up      ``step floor(s / step_depth)``                                  10 cm steps
stairs-down    ``step (n_max - floor(s / step_depth))``                        10 cm steps
hurdles        ``hurdle`` on bars ``hurdle_width`` wide every ``hurdle_spacing``  12 cm bars
               (square rings about the platform), 0 between
=============  =============================================================  =================

with ``theta = d max_slope_deg``, ``step = min_step + d (max_step - min_step)`` and
``hurdle = min_hurdle + d (max_hurdle - min_hurdle)``; a hurdle bar covers
``(s - hurdle_spacing / 2) mod hurdle_spacing < hurdle_width`` (the first half a spacing past the platform's edge). The grid is
MuJoCo heightfields, one per tile (``resolution`` m cells), its lowest point at z = 0; ``height_at`` samples the
same surface bilinearly. ``spawn_point(level, type_index)`` is a tile's centre.

``surface = "geoms"`` builds the flat, slope and stairs tiles from exact solids instead (rough and hurdle tiles stay
heightfields): a box under the whole grid with its top at z = 0, each pyramid face a convex prism between the tile's
diagonals (its top the face's plane), each stair ring four such prisms with flat tops. Why: a box foot on a heightfield
touches many prisms at once; humanoid22's walk, which never falls on a plane in 16 held-out episodes, fell in 1, 4 and
14 of 16 on the grid's *flat* level at 0.05, 0.1 and 0.2 m cells, and its environment runs 1.9x faster on the solids
(``tools/bench/bench_grid_surface.py``). Point-footed quadrupeds gain nothing (aliengo: 0.87x, the stair rings' prisms
cost the broad phase more than its sphere feet cost on a heightfield). The surface is the same function, so
``height_at`` is unchanged.
"""

from __future__ import annotations

import math
from functools import cached_property
from typing import Literal

import mujoco
import numpy as np
from gaitstack import Params, Terrain, add_heightfield, add_static_box, add_static_prism
from pydantic import Field

TYPES = ("flat", "rough", "slope-up", "slope-down", "stairs-up", "stairs-down", "hurdles")


class CurriculumGridParams(Params):
    types: tuple[str, ...] = Field(TYPES, min_length=1, description=f"terrain types, one column each, of {TYPES}")
    levels: int = Field(10, ge=1, le=50, description="difficulty levels, one row each")
    tile: float = Field(8.0, gt=2.0, description="tile side [m]")
    platform: float = Field(2.0, gt=0, description="flat start platform in each tile's centre [m]")
    resolution: float = Field(0.05, gt=0.005, le=0.2, description="heightfield cell [m]")
    max_rough: float = Field(0.05, ge=0, description="rough: peak-to-peak height at the hardest level [m]")
    max_slope_deg: float = Field(20.0, ge=0, lt=45, description="slopes at the hardest level [deg]")
    min_step: float = Field(0.02, ge=0, description="stairs: riser at level 0 [m]")
    max_step: float = Field(0.10, gt=0, description="stairs: riser at the hardest level [m]")
    step_depth: float = Field(0.3, gt=0.05, description="stairs: tread depth [m]")
    min_hurdle: float = Field(0.03, ge=0, description="hurdles: bar height at level 0 [m]")
    max_hurdle: float = Field(0.12, ge=0, description="hurdles: bar height at the hardest level [m]")
    hurdle_width: float = Field(0.1, gt=0, description="hurdles: bar width along the way [m]")
    hurdle_spacing: float = Field(1.0, gt=0, description="hurdles: distance between bars [m]")
    friction: float = Field(1.0, gt=0, description="sliding friction [-]")
    surface: Literal["heightfield", "geoms"] = Field(
        "heightfield",
        description="how flat, slope and stairs tiles are built: heightfields, or exact boxes and convex prisms "
        "(rough and hurdle tiles are heightfields either way)",
    )


class CurriculumGrid(Terrain):
    """The grid of tiles (module docstring); levels along +x from x = 0, types along +y from y = 0."""

    name = "curriculum-grid"

    def __init__(self, params: CurriculumGridParams) -> None:
        unknown = [t for t in params.types if t not in TYPES]
        if unknown:
            from gaitstack import GaitstackError

            raise GaitstackError(
                f"unknown terrain types {unknown}", where="curriculum-grid types", choices=TYPES, got=unknown[0]
            )
        self.params = params
        self._heights: np.ndarray | None = None

    @cached_property
    def _axes(self) -> tuple[np.ndarray, np.ndarray]:
        p = self.params
        ncol = int(round(p.levels * p.tile / p.resolution)) + 1
        nrow = int(round(len(p.types) * p.tile / p.resolution)) + 1
        return np.linspace(0.0, p.levels * p.tile, ncol), np.linspace(0.0, len(p.types) * p.tile, nrow)

    def difficulty(self, level: int) -> float:
        return level / max(self.params.levels - 1, 1)

    def spawn_point(self, level: int, type_index: int) -> tuple[float, float]:
        """Centre (x, y) [m] of the tile of ``level`` and terrain type ``type_index``."""
        t = self.params.tile
        return (level + 0.5) * t, (type_index + 0.5) * t

    def tile_heights(self, kind: str, d: float, rng: np.random.Generator, n: int) -> np.ndarray:
        """(n, n) heights of one tile [m] on an n x n grid over [-tile/2, tile/2]^2."""
        p = self.params
        u = np.linspace(-p.tile / 2, p.tile / 2, n)
        r = np.maximum(np.abs(u)[None, :], np.abs(u)[:, None])  # Chebyshev distance from the centre
        s = np.maximum(r - p.platform / 2, 0.0)
        s_max = p.tile / 2 - p.platform / 2
        theta = math.radians(d * p.max_slope_deg)
        step = p.min_step + d * (p.max_step - p.min_step)
        if kind == "rough":
            from scipy.ndimage import gaussian_filter

            noise = gaussian_filter(rng.standard_normal((n, n)), 1.0)
            h = noise / (noise.std() or 1.0) * (d * p.max_rough / 4)  # +-2 std ~ the peak-to-peak
            return np.clip(h, -d * p.max_rough / 2, d * p.max_rough / 2) + d * p.max_rough / 2
        if kind == "slope-up":
            return math.tan(theta) * s
        if kind == "slope-down":
            return math.tan(theta) * (s_max - s)
        if kind == "stairs-up":
            return step * np.floor(s / p.step_depth)
        if kind == "stairs-down":
            return step * (np.floor(s_max / p.step_depth) - np.floor(s / p.step_depth))
        if kind == "hurdles":
            hurdle = p.min_hurdle + d * (p.max_hurdle - p.min_hurdle)
            bar = (s > 0) & (np.mod(s - p.hurdle_spacing / 2, p.hurdle_spacing) < p.hurdle_width)
            bar &= s > p.hurdle_spacing / 2 - 1e-9
            return np.where(bar, hurdle, 0.0)
        return np.zeros((n, n))

    def heights(self, rng: np.random.Generator) -> np.ndarray:
        """The whole grid's heights (nrow, ncol) [m], rows along y, computed once."""
        if self._heights is not None:
            return self._heights
        p = self.params
        xs, ys = self._axes
        h = np.zeros((len(ys), len(xs)))
        cells = int(round(p.tile / p.resolution))
        for t, kind in enumerate(p.types):
            for level in range(p.levels):
                tile = self.tile_heights(kind, self.difficulty(level), rng, cells + 1)
                h[t * cells : (t + 1) * cells + 1, level * cells : (level + 1) * cells + 1] = tile
        h -= h.min()
        self._heights = h
        from scipy.interpolate import RegularGridInterpolator

        self._interp = RegularGridInterpolator((ys, xs), h)  # bilinear, as MuJoCo's surface
        return h

    def add_to(self, spec: mujoco.MjSpec, rng: np.random.Generator, prefix: str) -> None:
        """One heightfield geom per tile (they share their edge samples, so the surface is the one grid): a ray
        against one big heightfield tests far more cells than against the tiles its path crosses (a 24 x 32 depth
        image on the whole 36 x 30 m grid 31 ms, BENCHMARKS.md "The student's rays")."""
        p = self.params
        heights = self.heights(rng)
        cells = int(round(p.tile / p.resolution))
        solid = ("flat", "slope-up", "slope-down", "stairs-up", "stairs-down") if p.surface == "geoms" else ()
        if solid:
            half = (p.levels * p.tile / 2, len(p.types) * p.tile / 2)
            add_static_box(spec, f"{prefix}grid_base", (half[0], half[1], -0.05), (half[0], half[1], 0.05), p.friction)
        for t in range(len(p.types)):
            for level in range(p.levels):
                if p.types[t] in solid:
                    self._add_solid_tile(spec, f"{prefix}tile_{t}_{level}", p.types[t], level, t)
                    continue
                tile = heights[t * cells : (t + 1) * cells + 1, level * cells : (level + 1) * cells + 1]
                low = float(tile.min())
                centre = ((level + 0.5) * p.tile, (t + 0.5) * p.tile)
                add_heightfield(
                    spec, f"{prefix}hfield_{t}_{level}", tile - low, (p.tile, p.tile), centre, p.friction, base=low
                )

    def _add_solid_tile(self, spec: mujoco.MjSpec, name: str, kind: str, level: int, type_index: int) -> None:
        """One tile of the ``geoms`` surface: ``tile_heights``'s function as prisms over the grid's base box."""
        p = self.params
        d = self.difficulty(level)
        cx, cy = self.spawn_point(level, type_index)
        r_p, r_t = p.platform / 2, p.tile / 2
        s_max = r_t - r_p
        sides = ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))  # outward axis of each face

        def face(k: int, r0: float, z0: float, r1: float, z1: float, j: int) -> None:
            """The tile's part between the diagonals on side k from Chebyshev radius r0 (height z0) to r1 (z1)."""
            ax, ay = sides[k]
            bx, by = -ay, ax  # along the side
            corners = [(r0, -r0, z0), (r0, r0, z0), (r1, r1, z1), (r1, -r1, z1)]
            top = [(cx + a * ax + b * bx, cy + a * ay + b * by, z) for a, b, z in corners]
            add_static_prism(spec, f"{name}_{j}", np.array(top), -0.1, p.friction)

        def square(r: float, z: float) -> None:
            top = [(cx - r, cy - r, z), (cx + r, cy - r, z), (cx + r, cy + r, z), (cx - r, cy + r, z)]
            add_static_prism(spec, f"{name}_top", np.array(top), -0.1, p.friction)

        theta = math.radians(d * p.max_slope_deg)
        step = p.min_step + d * (p.max_step - p.min_step)
        if kind in ("slope-up", "slope-down") and theta > 0:
            rise = math.tan(theta) * s_max
            z_in, z_out = (0.0, rise) if kind == "slope-up" else (rise, 0.0)
            for k in range(4):
                face(k, r_p, z_in, r_t, z_out, k)
            if kind == "slope-down":
                square(r_p, rise)
        elif kind in ("stairs-up", "stairs-down") and step > 0:
            n = int(math.floor(s_max / p.step_depth + 1e-9))  # rings k = 0 .. n (the last one to the tile's edge)
            height = (lambda k: step * k) if kind == "stairs-up" else (lambda k: step * (n - k))
            j = 0
            for k in range(n + 1):
                r0, r1 = r_p + k * p.step_depth, min(r_p + (k + 1) * p.step_depth, r_t)
                z = height(k)
                if r1 <= r0 + 1e-9 or z <= 0.0:
                    continue
                if kind == "stairs-down" and k == 0:
                    square(r1, z)  # the platform and the first ring: one level
                    continue
                for side in range(4):
                    face(side, r0, z, r1, z, j)
                    j += 1

    def height_at(self, x: float, y: float) -> float:
        if self._heights is None:
            return -np.inf
        xs, ys = self._axes
        if not (xs[0] <= x <= xs[-1] and ys[0] <= y <= ys[-1]):
            return -np.inf
        return float(self._interp((y, x)))

    def heights_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """``height_at`` of N points in one interpolator call (N,) -> (N,) [m]."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        out = np.full(x.shape, -np.inf)
        if self._heights is None:
            return out
        xs, ys = self._axes
        inside = (xs[0] <= x) & (x <= xs[-1]) & (ys[0] <= y) & (y <= ys[-1])
        if inside.any():
            out[inside] = self._interp(np.stack([y[inside], x[inside]], axis=1))
        return out
