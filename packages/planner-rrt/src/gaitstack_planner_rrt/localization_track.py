"""The localisation figures of a navigation run: pose error along the way, convergence and recovery
travel, and the picture of it (map, particle clouds, true and estimated paths, error over time).

A track is (n, 7): t [s], true x, y [m], yaw [rad], estimated x, y [m], yaw [rad], one row per
follower step.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


def _settled_from(ok: np.ndarray) -> int | None:
    """The first index from which every entry of ``ok`` is True, None if the last one is False."""
    if not len(ok) or not ok[-1]:
        return None
    bad = np.flatnonzero(~ok)
    return int(bad[-1] + 1) if len(bad) else 0


def track_errors(track: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(position error [m], absolute yaw error [rad]) per row of a track."""
    error = np.hypot(track[:, 1] - track[:, 4], track[:, 2] - track[:, 5])
    yaw_error = np.abs(np.remainder(track[:, 3] - track[:, 6] + np.pi, 2 * np.pi) - np.pi)
    return error, yaw_error


def track_metrics(track: np.ndarray, converged_error: float, kidnap_t: float | None = None) -> dict[str, Any]:
    """Error statistics and convergence travel of a track (see the module).

    ``converged_after_m``: travel [m] until the position error fell below ``converged_error`` for
    good (before any kidnap); ``recovered_after_m``: the same from the kidnap on. ``tracking_*``: the
    error over the localised rows only (after convergence, outside kidnap-to-recovery).
    """
    if len(track) == 0:
        return {"samples": 0}
    t = track[:, 0]
    error, yaw_error = track_errors(track)
    travel = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(track[:, 1]), np.diff(track[:, 2])))])
    ok = error <= converged_error
    before = t < kidnap_t if kidnap_t is not None else np.ones(len(t), bool)
    first = _settled_from(ok[before])
    localised = np.zeros(len(t), bool)
    if first is not None:
        localised[first : int(before.sum())] = True
    out: dict[str, Any] = {
        "samples": len(t),
        "position_error_median_m": float(np.median(error)),
        "position_error_p95_m": float(np.percentile(error, 95)),
        "position_error_max_m": float(error.max()),
        "yaw_error_median_rad": float(np.median(yaw_error)),
        "yaw_error_p95_rad": float(np.percentile(yaw_error, 95)),
        "converged_after_m": None if first is None else float(travel[first]),
        "final_position_error_m": float(error[-1]),
    }
    if kidnap_t is not None:
        after = np.flatnonzero(~before)
        recovered = _settled_from(ok[after]) if len(after) else None
        out["recovered_after_m"] = None if recovered is None else float(travel[after[recovered]] - travel[after[0]])
        if recovered is not None:
            localised[after[recovered] :] = True
    if localised.any():
        out["tracking_position_error_median_m"] = float(np.median(error[localised]))
        out["tracking_position_error_p95_m"] = float(np.percentile(error[localised], 95))
        out["tracking_yaw_error_median_rad"] = float(np.median(yaw_error[localised]))
    return out


def plot_localization(grid, track: np.ndarray, snapshots: list[dict], path: Path, goal=None) -> Path:
    """Map with particle snapshots (colour: time), the true and estimated paths; error over time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gaitstack_planner_rrt.plan_plot import crop_to_known, draw_map

    g = grid.grid
    w, h = g.size_m
    fig, (ax, ax_err) = plt.subplots(
        2, 1, figsize=(8, 8 * h / max(w, 1e-9) + 2.5), gridspec_kw={"height_ratios": [3, 1]}
    )
    draw_map(ax, grid)
    if snapshots:
        t_end = max(track[-1, 0], 1e-9)
        cmap = plt.get_cmap("viridis")
        for snap in snapshots:
            p = snap["particles"]
            ax.scatter(p[:, 0], p[:, 1], s=2, color=cmap(snap["t"] / t_end), alpha=0.5, lw=0)
    ax.plot(track[:, 1], track[:, 2], color="tab:red", lw=1.5, label="true path")
    ax.plot(track[:, 4], track[:, 5], color="tab:blue", lw=1.0, ls="--", label="estimate")
    if goal is not None:
        ax.plot(*goal, "*", color="tab:red", ms=14, label="goal")
    crop_to_known(ax, g)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("localisation: particle clouds (colour: time), true path, estimate")
    ax.legend(loc="upper right", fontsize=8)
    error, yaw_error = track_errors(track)
    ax_err.plot(track[:, 0], error, color="tab:blue", label="position error [m]")
    ax_err.plot(track[:, 0], yaw_error, color="tab:orange", label="yaw error [rad]")
    ax_err.set_xlabel("time [s]")
    ax_err.set_yscale("symlog", linthresh=0.05)
    ax_err.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
