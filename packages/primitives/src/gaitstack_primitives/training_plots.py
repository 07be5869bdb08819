"""Learning-curve figure: mean reward per step, episode length, share of falls, tracking reward and
(where the run logged them) the policy's mean action std, the curriculum's mean terrain level and a latent
policy's share of steps in the bound."""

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
    panels: list[tuple[str, str]] = [
        ("mean_step_reward", "mean reward per step"),
        ("ep_length_s", "episode length [s]"),
        ("fell_share", "share of episodes ending in a fall"),
        ("track", "velocity-tracking reward\nper episode second"),
    ]
    # panels of what the run logged: the action std, a curriculum's level, a latent policy's bound share
    for key, name in (
        ("action_std", "policy action std\n(mean over joints)"),
        ("action_mean_outside", "share of means\npast the action clip"),
        ("terrain_level", "mean terrain level"),
        ("mean/gait", "share of steps\nin the bound"),
    ):
        if any(key in r for rows in series.values() for r in rows):
            panels.append((key, name))
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 2.4 * len(panels) + 0.4), sharex=True)
    for label, rows in series.items():
        if not rows:
            continue
        t = [r["timesteps"] for r in rows]
        for ax, (key, _) in zip(axes, panels):
            if key == "track":
                values = [
                    r.get("term/lin_vel_xy_tracking", np.nan) / r["ep_length_s"] if r["ep_length_s"] else np.nan
                    for r in rows
                ]
            else:
                values = [r.get(key, np.nan) for r in rows]
            smooth = key not in ("action_std",)
            ax.plot(t, _smooth(values, window) if smooth else values, label=label or None)
    for ax, (_, name) in zip(axes, panels):
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    if len(series) > 1:
        axes[0].legend()
    axes[-1].set_xlabel(f"samples (moving average over {window} rollouts)" if window > 1 else "samples")
    axes[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
