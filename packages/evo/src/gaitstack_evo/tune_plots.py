"""Plot of a tuning run: cost per trial with the best so far, and the speed of each trial."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def plot_tuning(entries: list[dict], path: Path, failed_cost: float, title: str = "") -> None:
    cost = np.array([e["cost"] for e in entries])
    speed = np.array([e["info"].get("speed", 0.0) for e in entries])
    ok = cost < failed_cost
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    n = np.arange(len(cost))
    a.semilogy(n[ok], cost[ok], ".", alpha=0.5, label="trial")
    a.semilogy(n, np.minimum.accumulate(cost) if len(cost) else cost, "-", label="best so far")
    a.set_ylabel("cost")
    a.legend()
    a.set_title(title + f"  ({int((~ok).sum())} failed trials not shown)")
    b.plot(n, speed, ".", alpha=0.6)
    b.set_ylabel("speed [m/s]")
    b.set_xlabel("trial")
    for ax in (a, b):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
