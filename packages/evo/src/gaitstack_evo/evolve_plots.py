"""Plots of evolution runs: fitness per generation, and distance / straightness / falls per friction."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def plot_fitness(generations: list[dict], path: Path, title: str = "") -> None:
    fig, ax = plt.subplots(figsize=(7, 4))
    if generations:
        x = [g["evaluations"] for g in generations]
        ax.plot(x, [g["best"] for g in generations], lw=2, label="best so far")
        ax.plot(x, [g["max"] for g in generations], alpha=0.7, label="generation best")
        ax.plot(x, [g["median"] for g in generations], alpha=0.7, label="generation median")
        top = max(g["best"] for g in generations)
        low = min(min(g["median"] for g in generations), generations[0]["max"])
        span = max(top - max(low, -abs(top) - 1), 1e-3)
        ax.set_ylim(max(low, -abs(top) - 1) - 0.1 * span, top + 0.1 * span)
    ax.set_xlabel("evaluations")
    ax.set_ylabel("fitness")
    ax.set_title(title)
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_sweep(
    sweep: list[dict] | dict[str, list[dict]], path: Path, train: list[float] | None = None, title: str = ""
) -> None:
    """One or several labelled sweeps (label -> rows) over the flat-ground frictions."""
    series = sweep if isinstance(sweep, dict) else {"best gait": sweep}
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for label, rows in series.items():
        flat = [r for r in rows if not r["waves"]]
        mu = [r["friction"] for r in flat]
        axes[0].plot(mu, [r["distance"] for r in flat], "o-", label=label)
        axes[1].plot(mu, [r["straightness"] for r in flat], "o-", label=label)
        axes[2].plot(mu, [int(r["fell"]) for r in flat], "o-", label=label)
    for ax, name in zip(axes, ("distance along x [m]", "straightness [-]", "fell (1 = yes)")):
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
        for mu in train or []:
            ax.axvline(mu, color="k", alpha=0.2, lw=3)
    axes[0].legend()
    axes[-1].set_xlabel("ground friction mu [-] (grey: trained on)")
    axes[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
