"""Learning-curve figure: mean reward per step, episode return and length, share of falls."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def plot_learning_curve(curve: list[dict] | dict[str, list[dict]], path: Path, title: str = "") -> None:
    """One curve, or several labelled ones (label -> rows) on the same axes (ablations)."""
    series = curve if isinstance(curve, dict) else {"": curve}
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for label, rows in series.items():
        if not rows:
            continue
        t = [r["timesteps"] for r in rows]
        axes[0].plot(t, [r["mean_step_reward"] for r in rows], label=label or None)
        axes[1].plot(t, [r["ep_length_s"] for r in rows], label=label or None)
        axes[2].plot(t, [r["fell_share"] for r in rows], label=label or None)
    for ax, name in zip(axes, ("mean reward per step", "episode length [s]", "share of episodes ending in a fall")):
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    if len(series) > 1:
        axes[0].legend()
    axes[-1].set_xlabel("samples")
    axes[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
