"""Nearest-neighbour search over a growing set of tree nodes.

scipy's cKDTree is static, so nodes are kept in a KD-tree rebuilt every ``rebuild_every``
insertions plus a small buffer of recent nodes searched by brute force; a query combines both.
Rebuilding costs O(n log n) every ``rebuild_every`` nodes, a query O(log n + rebuild_every).
"""

from __future__ import annotations

import numpy as np


class NearestNeighbors:
    def __init__(self, dim: int = 2, capacity: int = 1024, rebuild_every: int = 64) -> None:
        self.points = np.zeros((capacity, dim))
        self.n = 0
        self._tree = None  # scipy.spatial.cKDTree, built on first query
        self._in_tree = 0
        self._rebuild_every = rebuild_every

    def add(self, point: np.ndarray) -> int:
        if self.n == len(self.points):
            self.points = np.concatenate([self.points, np.zeros_like(self.points)])
        self.points[self.n] = point
        self.n += 1
        if self.n - self._in_tree >= self._rebuild_every:
            from scipy.spatial import cKDTree  # here: scipy.spatial costs 0.5 s at import

            self._tree = cKDTree(self.points[: self.n])
            self._in_tree = self.n
        return self.n - 1

    def nearest(self, point: np.ndarray) -> int:
        best, best_d = -1, np.inf
        if self._tree is not None:
            best_d, best = self._tree.query(point)
        if self.n > self._in_tree:
            diff = self.points[self._in_tree : self.n] - point
            d2 = (diff * diff).sum(axis=1)
            j = int(np.argmin(d2))
            if d2[j] < best_d * best_d:
                best = self._in_tree + j
        return int(best)

    def within(self, point: np.ndarray, radius: float) -> np.ndarray:
        """Indices of the nodes within ``radius`` of ``point``."""
        found = []
        if self._tree is not None:
            found = self._tree.query_ball_point(point, radius)
        if self.n > self._in_tree:
            recent = self.points[self._in_tree : self.n]
            found = list(found) + list(self._in_tree + np.flatnonzero(np.linalg.norm(recent - point, axis=1) <= radius))
        return np.asarray(found, dtype=int)
