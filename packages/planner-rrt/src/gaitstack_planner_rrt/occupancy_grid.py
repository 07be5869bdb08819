"""Occupancy grids in the ROS convention, world <-> grid transforms and inflation.

``data`` (rows, cols) int8 holds ROS values: 0 free, 100 occupied, -1 unknown, 1..99 in between;
row 0 is the *bottom* of the map (smallest y), as in ``nav_msgs/OccupancyGrid``. Continuous grid
coordinates (u, v) [cells] have cell (col c, row r) covering ``u in [c, c+1), v in [r, r+1)``:

    [x, y] = origin_xy + R(origin_yaw) @ (resolution * [u, v])
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from gaitstack import GaitstackError

FREE, OCCUPIED, UNKNOWN = 0, 100, -1

_STEPS: dict[int, np.ndarray] = {}


def _unit_steps(n: int) -> np.ndarray:
    """``linspace(0, 1, n + 1)``, cached: segment checks ask for the same few lengths again and again."""
    t = _STEPS.get(n)
    if t is None:
        t = _STEPS[n] = np.linspace(0.0, 1.0, n + 1)
    return t


def segment_lengths(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(k,) lengths of the segments a[i] -> b[i] (k, 2): the one formula ``free_length`` returns for a free
    segment, so that ``free_length(a, b) >= segment_lengths(a, b)`` tests freedom exactly."""
    d = b - a
    return np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1])


@dataclass(frozen=True)
class OccupancyGrid:
    data: np.ndarray  # (rows, cols) int8
    resolution: float  # [m / cell]
    origin: tuple[float, float, float]  # (x [m], y [m], yaw [rad]) of the lower-left corner of cell (0, 0)
    source: str = ""

    @property
    def shape(self) -> tuple[int, int]:
        return self.data.shape

    @property
    def size_m(self) -> tuple[float, float]:
        """(width along x, height along y) [m]."""
        rows, cols = self.data.shape
        return cols * self.resolution, rows * self.resolution

    def _rot(self) -> np.ndarray:
        c, s = np.cos(self.origin[2]), np.sin(self.origin[2])
        return np.array([[c, -s], [s, c]])

    def world_to_grid(self, xy: np.ndarray) -> np.ndarray:
        """World points (..., 2) [m] -> continuous grid coordinates (..., 2) [cells] (u = col, v = row)."""
        rel = np.asarray(xy, dtype=float) - np.asarray(self.origin[:2])
        return rel @ self._rot() / self.resolution

    def grid_to_world(self, uv: np.ndarray) -> np.ndarray:
        """Continuous grid coordinates (..., 2) [cells] -> world points (..., 2) [m]."""
        return np.asarray(uv, dtype=float) * self.resolution @ self._rot().T + np.asarray(self.origin[:2])

    def cell_center(self, col: int, row: int) -> np.ndarray:
        return self.grid_to_world(np.array([col + 0.5, row + 0.5]))

    def contains(self, uv: np.ndarray) -> np.ndarray:
        rows, cols = self.data.shape
        uv = np.asarray(uv)
        return (uv[..., 0] >= 0) & (uv[..., 0] < cols) & (uv[..., 1] >= 0) & (uv[..., 1] < rows)

    def obstacles(self, unknown_is_obstacle: bool = True, occupied_from: int = 50) -> np.ndarray:
        """(rows, cols) bool: cells a robot may not enter before inflation."""
        blocked = self.data >= occupied_from
        if unknown_is_obstacle:
            blocked |= self.data < 0
        return blocked

    def inflate(self, radius: float, unknown_is_obstacle: bool = True) -> InflatedGrid:
        """Block every cell whose centre lies within ``radius`` [m] of an obstacle cell's centre."""
        if radius < 0:
            raise GaitstackError(f"inflation radius must be >= 0, got {radius}", where="robot_radius")
        obstacles = self.obstacles(unknown_is_obstacle)
        if obstacles.all():
            distance = np.zeros(obstacles.shape)
        elif not obstacles.any():
            distance = np.full(obstacles.shape, np.inf)
        else:
            from scipy.ndimage import distance_transform_edt  # here: scipy.ndimage costs 0.4 s at import

            distance = distance_transform_edt(~obstacles) * self.resolution  # [m] to the nearest obstacle centre
        return InflatedGrid(self, obstacles | (distance <= radius), distance, radius)


@dataclass(frozen=True)
class InflatedGrid:
    """The grid a point robot of radius ``radius`` plans on: ``blocked`` (rows, cols) bool and
    ``clearance`` (rows, cols) [m], the distance from each cell centre to the nearest obstacle."""

    grid: OccupancyGrid
    blocked: np.ndarray
    clearance: np.ndarray
    radius: float

    @cached_property
    def free_fraction(self) -> float:
        return float((~self.blocked).mean())

    @cached_property
    def free_index(self) -> np.ndarray:
        """(m,) flat row-major indices of the free cells, int32 where they fit (4 bytes per free cell:
        64 M cells of an 8000 x 8000 map take 256 MB, not the 1 GB of (col, row) floats)."""
        index = np.flatnonzero(~self.blocked.ravel())
        return index.astype(np.int32) if self.blocked.size < 2**31 else index

    def free_cell(self, k: int) -> np.ndarray:
        """(2,) float (col, row) of the ``k``-th free cell in row-major order."""
        row, col = divmod(int(self.free_index[k]), self.blocked.shape[1])
        return np.array([col, row], dtype=float)

    @property
    def free_cells(self) -> np.ndarray:
        """(m, 2) float (col, row) of every free cell (built on each call; planners use free_cell)."""
        rows, cols = np.divmod(self.free_index, self.blocked.shape[1])
        return np.column_stack([cols, rows]).astype(float)

    def is_free_uv(self, uv: np.ndarray) -> np.ndarray:
        """Free test of continuous grid points (..., 2); outside the map is blocked."""
        uv = np.asarray(uv, dtype=float)
        inside = self.grid.contains(uv)
        cols = np.clip(np.floor(uv[..., 0]).astype(int), 0, self.blocked.shape[1] - 1)
        rows = np.clip(np.floor(uv[..., 1]).astype(int), 0, self.blocked.shape[0] - 1)
        return inside & ~self.blocked[rows, cols]

    def clearance_uv(self, uv: np.ndarray) -> np.ndarray:
        uv = np.asarray(uv, dtype=float)
        cols = np.clip(np.floor(uv[..., 0]).astype(int), 0, self.blocked.shape[1] - 1)
        rows = np.clip(np.floor(uv[..., 1]).astype(int), 0, self.blocked.shape[0] - 1)
        return np.where(self.grid.contains(uv), self.clearance[rows, cols], 0.0)

    def segment_free(self, a: np.ndarray, b: np.ndarray, step: float) -> bool:
        """Whether the segment a -> b (grid coordinates) is free, sampled every ``step`` cells
        (both ends included). The planners' innermost call: kept to a few numpy operations."""
        d0, d1 = b[0] - a[0], b[1] - a[1]
        n = max(int(np.ceil(np.hypot(d0, d1) / step)), 1)
        t = _unit_steps(n)
        u = a[0] + t * d0
        v = a[1] + t * d1
        rows, cols = self.blocked.shape
        if min(u[0], u[-1]) < 0 or min(v[0], v[-1]) < 0 or max(u[0], u[-1]) >= cols or max(v[0], v[-1]) >= rows:
            return False  # a straight segment stays inside the map iff both ends do
        return not self.blocked[v.astype(np.intp), u.astype(np.intp)].any()

    def free_length(self, a: np.ndarray, b: np.ndarray, step: float, chunk: int = 64) -> np.ndarray:
        """How far each segment a[i] -> b[i] (k, 2) [cells] runs free from a[i], sampled every ``step``
        cells: (k,) [cells], the distance of the last free sample before the first blocked one, and
        exactly the segment's length where the whole segment is free. Ends outside the map count as
        blocked (a straight segment stays inside the map iff both ends do).

        The batched planners' edge and ray check: the samples of all k segments are looked up together,
        ``chunk`` per segment at first and twice as many each time after, only for the segments still
        free (a maze's rays mostly stop within a few cells; the few long free ones go on)."""
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        d = b - a
        length = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1])  # segment_lengths, d reused
        free = length.copy()
        if len(a) == 0:
            return free
        n = np.maximum(np.ceil(length / step), 1.0)  # intervals per segment
        inv_n = 1.0 / n
        rows, cols = self.blocked.shape
        flat = self._blocked_flat
        ends = np.concatenate([a, b])
        if ends.min() >= 0.0 and ends[:, 0].max() < cols and ends[:, 1].max() < rows:
            active = np.arange(len(a))  # the planners' case: every end inside, no per-segment test
        else:
            inside = self.grid.contains(a) & self.grid.contains(b)
            free[~inside] = 0.0
            active = np.flatnonzero(inside)
        start, size, last = 0, chunk, int(n.max())
        while len(active) and start <= last:
            j = np.arange(start, min(start + size, last + 1), dtype=float)
            # (active, chunk) fractions as segment_free's linspace makes them (j * (1 / n), the end exactly 1):
            # the same samples to the last bit; past the end repeats the end
            t = np.where(j >= n[active, None], 1.0, j * inv_n[active, None])
            u = (a[active, :1] + t * d[active, :1]).astype(np.intp)
            v = (a[active, 1:] + t * d[active, 1:]).astype(np.intp)
            np.minimum(u, cols - 1, out=u)  # between inside ends every sample is inside, but for rounding
            np.minimum(v, rows - 1, out=v)  # at the map's far edges
            hit_table = flat[v * cols + u]
            hit = hit_table.any(axis=1)
            if hit.any():
                first = start + np.argmax(hit_table[hit], axis=1)  # the first blocked sample
                stopped = active[hit]
                free[stopped] = np.maximum(first - 1, 0) * length[stopped] * inv_n[stopped]
                active = active[~hit]
            start, size = start + size, 2 * size
            active = active[n[active] >= start]  # the segments with samples left
        return free

    @cached_property
    def _blocked_flat(self) -> np.ndarray:
        return self.blocked.ravel()

    def segments_free(self, a: np.ndarray, b: np.ndarray, step: float) -> np.ndarray:
        """(k,) bool: whether each segment a[i] -> b[i] (k, 2) is free: ``segment_free`` for k at once, at
        the same samples."""
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        return self.is_free_uv(a) & (self.free_length(a, b, step) >= segment_lengths(a, b))

    def path_free(self, uv_path: np.ndarray, step: float) -> bool:
        return all(self.segment_free(p, q, step) for p, q in zip(uv_path[:-1], uv_path[1:]))
