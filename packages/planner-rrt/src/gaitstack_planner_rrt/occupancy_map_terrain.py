"""``occupancy-map``: MuJoCo walls from a map's occupied cells, merged into few boxes.

Merging: each grid row's occupied cells are cut into maximal horizontal runs; a run then grows
upward while the rows above hold exactly the same run. Every resulting rectangle becomes one static
box. The map may be scaled (``scale`` multiplies the resolution and the origin) so that a map made
for a small robot fits a larger one.
"""

from __future__ import annotations

from functools import cached_property
from pathlib import Path
from typing import Annotated

import mujoco
import numpy as np
from gaitstack import GaitstackError, Params, Terrain, add_static_box
from pydantic import AfterValidator, Field

from gaitstack_planner_rrt.occupancy_grid import OccupancyGrid
from gaitstack_planner_rrt.ros_map import load_map, load_map_meta


def _valid_map(value: str) -> str:
    if not Path(value).is_file():
        raise ValueError(f"map file '{value}' does not exist (from {Path.cwd()})")
    try:
        load_map_meta(value)
    except GaitstackError as exc:
        raise ValueError(exc.message) from None
    return value


MapFile = Annotated[str, AfterValidator(_valid_map)]
"""A map_server YAML path that must exist and whose YAML must be valid when the manifest is validated
(the image is read when the map is built)."""


class MapParams(Params):
    map: MapFile = Field(..., description="map_server YAML file, relative to the working directory")
    scale: float = Field(1.0, gt=0, description="multiplies resolution and origin [-]")
    wall_height: float = Field(0.5, gt=0, description="height of the wall boxes [m]")
    unknown_as_walls: bool = Field(False, description="also build walls from unknown cells")
    friction: float = Field(0.8, gt=0, description="wall friction [-]")


def scaled_map(path: str, scale: float) -> OccupancyGrid:
    grid = load_map(path)
    ox, oy, yaw = grid.origin
    return OccupancyGrid(grid.data, grid.resolution * scale, (ox * scale, oy * scale, yaw), grid.source)


def merge_rectangles(mask: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Cover the True cells of ``mask`` (rows, cols) by rectangles (row0, col0, row1, col1), exclusive ends."""
    rows, _ = mask.shape
    open_runs: dict[tuple[int, int], int] = {}  # (c0, c1) -> starting row
    out = []
    for r in range(rows + 1):
        runs = set()
        if r < rows:
            line = np.concatenate([[False], mask[r], [False]])
            edges = np.flatnonzero(np.diff(line.astype(np.int8)))
            runs = {(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2])}
        for run in list(open_runs):
            if run not in runs:
                out.append((open_runs.pop(run), run[0], r, run[1]))
        for run in runs:
            open_runs.setdefault(run, r)
    return out


class OccupancyMapTerrain(Terrain):
    name = "occupancy-map"

    def __init__(self, params: MapParams) -> None:
        self.params = params

    @cached_property
    def grid(self) -> OccupancyGrid:
        return scaled_map(self.params.map, self.params.scale)

    @cached_property
    def rectangles(self) -> list[tuple[int, int, int, int]]:
        mask = self.grid.obstacles(unknown_is_obstacle=self.params.unknown_as_walls)
        return merge_rectangles(mask)

    def add_to(self, spec: mujoco.MjSpec, rng: np.random.Generator, prefix: str) -> None:
        g, h = self.grid, self.params.wall_height
        yaw = g.origin[2]
        for k, (r0, c0, r1, c1) in enumerate(self.rectangles):
            center = g.grid_to_world(np.array([(c0 + c1) / 2, (r0 + r1) / 2]))
            half = ((c1 - c0) * g.resolution / 2, (r1 - r0) * g.resolution / 2, h / 2)
            add_static_box(
                spec,
                f"{prefix}wall{k}",
                (center[0], center[1], h / 2),
                half,
                self.params.friction,
                yaw=yaw,
                rgba=(0.45, 0.45, 0.5, 1.0),
            )
