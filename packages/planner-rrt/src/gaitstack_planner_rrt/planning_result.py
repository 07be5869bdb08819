"""What a planner returns, and the error when it finds nothing."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from gaitstack import GaitstackError


class PlanningError(GaitstackError):
    """No path was found within the planner's budget (never a silent bad path)."""


@dataclass
class PlanResult:
    """A planned path in continuous grid coordinates (k, 2) [cells], with the tree for pictures.

    ``edges`` (m, 2, 2) are the tree's edges (both trees for RRT-Connect); ``raw_path`` is the path
    before smoothing; times are wall-clock [s].
    """

    path: np.ndarray
    raw_path: np.ndarray
    edges: np.ndarray
    planner: str
    nodes: int
    time_to_first_path_s: float
    time_s: float
    iterations: int
    stats: dict = field(default_factory=dict)

    @property
    def length_cells(self) -> float:
        return float(np.linalg.norm(np.diff(self.path, axis=0), axis=1).sum())


def trace(parents: np.ndarray, points: np.ndarray, leaf: int) -> np.ndarray:
    """Path (k, 2) from the root to ``leaf`` through ``parents`` (-1 at the root)."""
    out = []
    node = leaf
    while node >= 0:
        out.append(points[node])
        node = int(parents[node])
    return np.array(out[::-1])
