"""One picture of a planning problem: the map, the inflated margin, the tree, the planned path and,
when given, the path actually walked."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from gaitstack_planner_rrt.occupancy_grid import InflatedGrid
from gaitstack_planner_rrt.planning_result import PlanResult


def plot_plan(
    grid: InflatedGrid,
    result: PlanResult | None,
    path: Path,
    *,
    walked: np.ndarray | None = None,
    start: np.ndarray | None = None,
    goal: np.ndarray | None = None,
    title: str = "",
) -> Path:
    g = grid.grid
    w, h = g.size_m
    fig, ax = plt.subplots(figsize=(8, 8 * h / max(w, 1e-9) if w > 0 else 8))
    draw_map(ax, grid, margin=True)
    if result is not None:
        if len(result.edges):
            seg = g.grid_to_world(result.edges.reshape(-1, 2)).reshape(-1, 2, 2)
            from matplotlib.collections import LineCollection

            ax.add_collection(LineCollection(seg, colors="tab:green", linewidths=0.4, alpha=0.6, label="tree"))
        raw = g.grid_to_world(result.raw_path)
        ax.plot(raw[:, 0], raw[:, 1], color="tab:orange", lw=1.0, alpha=0.8, label="raw path")
        smooth = g.grid_to_world(result.path)
        ax.plot(smooth[:, 0], smooth[:, 1], color="tab:blue", lw=2.0, label=f"planned ({result.planner})")
    if walked is not None:
        ax.plot(walked[:, 0], walked[:, 1], color="tab:red", lw=1.5, label="walked")
    if start is not None:
        ax.plot(*start, "o", color="tab:blue", ms=8, label="start")
    if goal is not None:
        ax.plot(*goal, "*", color="tab:red", ms=14, label="goal")
    crop_to_known(ax, g)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title or "plan")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def draw_map(ax, grid: InflatedGrid, margin: bool = False) -> None:
    """The occupancy map on ``ax`` in world coordinates: occupied black, unknown grey, and with
    ``margin`` the inflated margin pale blue."""
    g = grid.grid
    rows, cols = g.shape
    w, h = g.size_m
    ox, oy = g.origin[:2]
    image = np.full((rows, cols, 3), 1.0)
    if margin:
        image[grid.blocked] = (0.85, 0.85, 0.92)
    image[g.data < 0] = (0.75, 0.75, 0.75)
    image[g.data >= 50] = (0.1, 0.1, 0.1)
    ax.imshow(image, origin="lower", extent=(ox, ox + w, oy, oy + h), interpolation="nearest")


def crop_to_known(ax, g) -> None:
    """Limit ``ax`` to the known part of the map, with a 0.5 m margin."""
    known = np.argwhere(g.data >= 0)
    if len(known):
        lo = g.grid_to_world(known.min(axis=0)[::-1].astype(float)) - 0.5
        hi = g.grid_to_world(known.max(axis=0)[::-1].astype(float) + 1) + 0.5
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
