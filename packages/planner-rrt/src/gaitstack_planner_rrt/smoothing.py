"""Shortcut smoothing with re-validation of every new segment at the collision-check step.

1. Greedy pass: from each kept point, jump to the farthest later vertex the straight segment to
   which is free.
2. Random shortcuts (seeded): pick two points anywhere on the path (not only vertices); if the
   segment between them is free, replace the part in between.

Every segment that enters the path is checked with ``grid.segment_free(a, b, check_step)``, and the
final path is checked once more as a whole.
"""

from __future__ import annotations

import numpy as np

from gaitstack_planner_rrt.occupancy_grid import InflatedGrid


def _length(path: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def greedy_shortcut(path: np.ndarray, grid: InflatedGrid, check_step: float) -> np.ndarray:
    out = [path[0]]
    i = 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not grid.segment_free(path[i], path[j], check_step):
            j -= 1
        out.append(path[j])
        i = j
    return np.array(out)


def _point_at(path: np.ndarray, cum: np.ndarray, s: float) -> tuple[np.ndarray, int]:
    """Point at arc length s and the index of the segment it lies on."""
    k = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(path) - 2))
    seg = cum[k + 1] - cum[k]
    t = 0.0 if seg <= 0 else (s - cum[k]) / seg
    return path[k] + t * (path[k + 1] - path[k]), k


def smooth_path(
    path: np.ndarray, grid: InflatedGrid, check_step: float, rng: np.random.Generator, iterations: int = 200
) -> np.ndarray:
    if len(path) <= 2:
        return path.copy()
    best = greedy_shortcut(path, grid, check_step)
    for _ in range(iterations):
        if len(best) <= 2:
            break
        cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(best, axis=0), axis=1))])
        s1, s2 = np.sort(rng.uniform(0.0, cum[-1], 2))
        p1, k1 = _point_at(best, cum, s1)
        p2, k2 = _point_at(best, cum, s2)
        if k1 == k2:
            continue
        if grid.segment_free(p1, p2, check_step):
            candidate = np.vstack([best[: k1 + 1], p1, p2, best[k2 + 1 :]])
            if _length(candidate) < _length(best) - 1e-9:
                best = candidate
    best = greedy_shortcut(best, grid, check_step)
    if not grid.path_free(best, check_step):  # belt and braces: never hand back a colliding path
        return path.copy()
    return best
