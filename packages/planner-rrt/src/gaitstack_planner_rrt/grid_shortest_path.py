"""The shortest 8-connected grid path (what grid A* returns), as the length reference.

Dijkstra from scipy's compiled csgraph over the free cells of the inflated grid: it returns the same
optimal length as A* with the octile heuristic, and runs in C rather than a Python priority loop.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from gaitstack_planner_rrt.occupancy_grid import InflatedGrid

_MOVES = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


def grid_graph(grid: InflatedGrid) -> sp.csr_matrix:
    free = ~grid.blocked
    rows, cols = free.shape
    index = np.arange(rows * cols).reshape(rows, cols)
    src, dst, w = [], [], []
    for dr, dc in _MOVES:
        r0, r1 = max(0, -dr), rows - max(0, dr)
        c0, c1 = max(0, -dc), cols - max(0, dc)
        a = free[r0:r1, c0:c1]
        b = free[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        ok = a & b
        if dr and dc:  # no corner cutting between two blocked side cells
            ok &= free[r0 + dr : r1 + dr, c0:c1] & free[r0:r1, c0 + dc : c1 + dc]
        src.append(index[r0:r1, c0:c1][ok])
        dst.append(index[r0 + dr : r1 + dr, c0 + dc : c1 + dc][ok])
        w.append(np.full(int(ok.sum()), np.hypot(dr, dc)))
    return sp.csr_matrix((np.concatenate(w), (np.concatenate(src), np.concatenate(dst))), shape=(rows * cols,) * 2)


def shortest_length_cells(
    grid: InflatedGrid, start_uv: np.ndarray, goal_uv: np.ndarray, graph: sp.csr_matrix | None = None
) -> float:
    """Length [cells] of the shortest 8-connected path between the cells holding start and goal
    (inf when none)."""
    cols = grid.blocked.shape[1]
    s = int(np.floor(start_uv[1])) * cols + int(np.floor(start_uv[0]))
    g = int(np.floor(goal_uv[1])) * cols + int(np.floor(goal_uv[0]))
    dist = dijkstra(graph if graph is not None else grid_graph(grid), indices=s, min_only=True)
    return float(dist[g])
