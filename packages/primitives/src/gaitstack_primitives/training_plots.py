"""Learning-curve figure: mean reward per step, episode length, share of falls, tracking reward and
(where the run logged it) the policy's mean action std."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _smooth(values: list[float], window: int) -> np.ndarray:
    """NaN-aware moving average over ``window`` rollouts (rollouts without finished episodes are NaN)."""
    v = np.asarray(values, dtype=float)
    if window <= 1 or len(v) < 2 * window:
        return v
    ok = np.isfinite(v)
    kernel = np.ones(window)
    num = np.convolve(np.where(ok, v, 0.0), kernel, mode="same")
    den = np.convolve(ok.astype(float), kernel, mode="same")
    return np.where(den > 0, num / np.maximum(den, 1e-12), np.nan)


def plot_learning_curve(
    curve: list[dict] | dict[str, list[dict]], path: Path, title: str = "", window: int = 25
) -> None:
    """One curve, or several labelled ones (label -> rows) on the same axes (ablations), each
    smoothed over ``window`` rollouts."""
    series = curve if isinstance(curve, dict) else {"": curve}
    with_std = any("action_std" in r for rows in series.values() for r in rows)
    fig, axes = plt.subplots(5 if with_std else 4, 1, figsize=(7, 12 if with_std else 10), sharex=True)
    for label, rows in series.items():
        if not rows:
            continue
        t = [r["timesteps"] for r in rows]
        for ax, key in zip(axes, ("mean_step_reward", "ep_length_s", "fell_share")):
            ax.plot(t, _smooth([r[key] for r in rows], window), label=label or None)
        track = [
            r.get("term/lin_vel_xy_tracking", np.nan) / r["ep_length_s"] if r["ep_length_s"] else np.nan for r in rows
        ]
        axes[3].plot(t, _smooth(track, window), label=label or None)
        if with_std:
            axes[4].plot(t, [r.get("action_std", np.nan) for r in rows], label=label or None)
    for ax, name in zip(
        axes,
        (
            "mean reward per step",
            "episode length [s]",
            "share of episodes ending in a fall",
            "velocity-tracking reward\nper episode second",
            "policy action std\n(mean over joints)",
        ),
    ):
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    if len(series) > 1:
        axes[0].legend()
    axes[-1].set_xlabel(f"samples (moving average over {window} rollouts)" if window > 1 else "samples")
    axes[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
