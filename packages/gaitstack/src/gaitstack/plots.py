"""The run folder's plots: velocity tracking, base height and orientation, footfalls, torques."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from gaitstack.sim.recorder import Recording


def plot_velocity(rec: Recording, path: Path) -> None:
    fig, axes = plt.subplots(3, 1, figsize=(9, 6.5), sharex=True)
    actual = [rec.heading_vel[:, 0], rec.heading_vel[:, 1], rec.yaw_rate]
    labels = ["vx [m/s]", "vy [m/s]", "yaw rate [rad/s]"]
    for i, ax in enumerate(axes):
        ax.plot(rec.t, rec.command[:, i], "k--", lw=1.2, label="commanded")
        ax.plot(rec.t, actual[i], lw=1.0, label="actual")
        ax.set_ylabel(labels[i])
        ax.grid(alpha=0.3)
    axes[0].legend(
        loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0
    )  # outside the axes: never over the data
    axes[0].set_title("Base velocity, heading frame: commanded vs actual")
    axes[-1].set_xlabel("time [s]")
    _save(fig, path)


def plot_base(rec: Recording, path: Path, ground: np.ndarray | None = None) -> None:
    fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    height = rec.base_pos[:, 2] - (ground if ground is not None else 0.0)
    axes[0].plot(rec.t, height)
    axes[0].set_ylabel("base height over terrain [m]")
    axes[0].grid(alpha=0.3)
    for i, name in enumerate(("roll", "pitch", "yaw")):
        axes[1].plot(rec.t, np.degrees(rec.rpy[:, i]), label=name)
    axes[1].set_ylabel("orientation [deg]")
    axes[1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    axes[1].grid(alpha=0.3)
    axes[1].set_xlabel("time [s]")
    axes[0].set_title("Base height and orientation")
    _save(fig, path)


def plot_footfalls(rec: Recording, path: Path) -> None:
    """Footfall (gait) diagram: a bar per foot where it touches the ground."""
    nf = len(rec.foot_names)
    fig, ax = plt.subplots(figsize=(9, 0.5 + 0.45 * nf))
    dt = float(np.median(np.diff(rec.t))) if rec.n > 1 else 0.0
    for i in range(len(rec.foot_names)):
        contact = rec.foot_contact[:, i].astype(np.int8)
        edges = np.flatnonzero(np.diff(np.concatenate([[0], contact, [0]])))
        spans = [(rec.t[s], (rec.t[min(e, rec.n) - 1] - rec.t[s]) + dt) for s, e in zip(edges[::2], edges[1::2])]
        ax.broken_barh(spans, (i - 0.4, 0.8), color="0.2")
    ax.set_yticks(range(nf), rec.foot_names)
    ax.invert_yaxis()
    ax.set_xlabel("time [s]")
    ax.set_title("Footfalls (dark: foot in contact)")
    if rec.n:
        ax.set_xlim(rec.t[0], rec.t[-1] + dt)
    _save(fig, path)


def plot_torques(rec: Recording, path: Path, limits: np.ndarray | None = None) -> None:
    n = len(rec.joint_names)
    cols = 3 if n % 3 == 0 and n <= 12 else 4
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 1.8 * rows + 0.6), sharex=True, squeeze=False)
    for j, ax in enumerate(axes.ravel()):
        if j >= n:
            ax.axis("off")
            continue
        ax.plot(rec.t, rec.tau[:, j], lw=0.8)
        if limits is not None:
            ax.axhline(limits[j], color="r", lw=0.6, ls=":")
            ax.axhline(-limits[j], color="r", lw=0.6, ls=":")
        ax.set_title(rec.joint_names[j], fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    fig.suptitle("Joint torques [N m] (dotted: limits)")
    fig.supxlabel("time [s]", fontsize=9)
    _save(fig, path)


def _save(fig: plt.Figure, path: Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
