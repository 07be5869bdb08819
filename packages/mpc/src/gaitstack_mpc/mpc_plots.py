"""Plots of an MPC run, laid out like published MPC reports."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def plot_mpc_run(rec, path: Path, foot_names: tuple[str, ...]) -> Path:
    """CoM position, linear and angular velocity, and per-leg vertical GRF (MPC plan) over time."""
    t = rec.t
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    for i, label in enumerate("xyz"):
        axes[0].plot(t, rec.base_pos[:, i], label=label)
    axes[0].set_ylabel("CoM position [m]")
    for i, label in enumerate(("vx", "vy", "vz")):
        line = axes[1].plot(t, rec.heading_vel[:, i], label=f"{label} actual")[0]
        if i < 2:
            axes[1].plot(t, rec.command[:, i], "--", color=line.get_color(), lw=1, label=f"{label} command")
    axes[1].set_ylabel("linear velocity,\nheading frame [m/s]")
    for i, label in enumerate(("wx", "wy", "wz")):
        axes[2].plot(t, rec.base_ang_vel[:, i], label=label)
    axes[2].plot(t, rec.command[:, 2], "k--", lw=1, label="yaw rate command")
    axes[2].set_ylabel("angular velocity,\nbody frame [rad/s]")
    fz = np.asarray(rec.extra.get("mpc_fz", []), dtype=float)
    if fz.ndim == 2 and len(fz) == rec.n:
        for i, name in enumerate(foot_names):
            axes[3].plot(t, fz[:, i], lw=0.8, label=name)
    axes[3].set_ylabel("vertical GRF,\nMPC [N]")
    axes[3].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(
            loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=7
        )  # outside the axes: never over the data
    axes[0].set_title("Convex MPC run")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
