"""Nearest-neighbour search over a growing set of tree nodes.

scipy's cKDTree is static, so nodes are kept in a KD-tree rebuilt once the buffer of nodes added since
the last build reaches ``max(rebuild_every, n / 8)`` (n the nodes in the tree), plus that buffer, searched
by brute force; a query combines both. The geometric rebuild keeps the total build cost O(n log n) over a
tree's life, a single query O(log n + buffer), a batch of k queries one KD-tree call and one (k, buffer)
distance table.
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

    def _grow(self, extra: int) -> None:
        if self.n + extra > len(self.points):
            size = max(2 * len(self.points), self.n + extra)
            self.points = np.concatenate([self.points, np.zeros((size - len(self.points), self.points.shape[1]))])

    def _maybe_rebuild(self) -> None:
        if self.n - self._in_tree >= max(self._rebuild_every, self._in_tree // 8):
            from scipy.spatial import cKDTree  # here: scipy.spatial costs 0.5 s at import

            # unbalanced and not compacted: builds in ~half the time, queries as fast (random tree nodes)
            self._tree = cKDTree(self.points[: self.n], balanced_tree=False, compact_nodes=False)
            self._in_tree = self.n

    def add(self, point: np.ndarray) -> int:
        self._grow(1)
        self.points[self.n] = point
        self.n += 1
        self._maybe_rebuild()
        return self.n - 1

    def add_many(self, points: np.ndarray) -> np.ndarray:
        """Add points (k, dim); returns their indices (k,)."""
        k = len(points)
        self._grow(k)
        self.points[self.n : self.n + k] = points
        self.n += k
        self._maybe_rebuild()
        return np.arange(self.n - k, self.n)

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

    def nearest_many(self, points: np.ndarray) -> np.ndarray:
        """Index of the nearest node to each of points (k, dim): (k,) int."""
        k = len(points)
        best, best_d2 = np.full(k, -1), np.full(k, np.inf)
        if self._tree is not None:
            d, best = self._tree.query(points)
            best_d2 = d * d
        if self.n > self._in_tree:
            recent = self.points[self._in_tree : self.n]
            # (k, buffer) squared distances as |p|^2 - 2 p.r + |r|^2: one matrix product, no (k, buffer, dim) table
            d2 = (points * points).sum(axis=1)[:, None] - 2.0 * points @ recent.T + (recent * recent).sum(axis=1)
            j = np.argmin(d2, axis=1)
            closer = d2[np.arange(k), j] < best_d2
            best = np.where(closer, self._in_tree + j, best)
        return np.asarray(best, dtype=np.intp)

    def within(self, point: np.ndarray, radius: float) -> np.ndarray:
        """Indices of the nodes within ``radius`` of ``point``."""
        found = []
        if self._tree is not None:
            found = self._tree.query_ball_point(point, radius)
        if self.n > self._in_tree:
            recent = self.points[self._in_tree : self.n]
            found = list(found) + list(self._in_tree + np.flatnonzero(np.linalg.norm(recent - point, axis=1) <= radius))
        return np.asarray(found, dtype=int)
