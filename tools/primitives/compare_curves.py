"""Training runs side by side at equal samples: a table of their learning curves at given sample counts (A/B tests).

    uv run python tools/primitives/compare_curves.py results/primitives/train-aliengo-trot-plane \
        results/primitives/train-aliengo-trot-plane-v2 --at 1 2 4 5 [--columns eval/vx_error ep_length_s ...]

Each run's curve is read as tools/primitives/learning_curves.py reads it; at each mark (millions of samples) the
table shows, per run and column, the last held-out evaluation up to the mark (evaluations come every 1 M samples,
just past each mark) or the mean of the training rollouts within 0.5 M samples before it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from learning_curves import load

DEFAULT_COLUMNS = ["ep_length_s", "fell_share", "eval/fell_share", "eval/vx_error", "eval/yaw_rate_error"]


def value_at(rows: list[dict], column: str, samples: float) -> float:
    """The column at ``samples``: the last evaluation up to it (one that came within 25 k samples after the mark
    counts: evaluations fall just past their marks), or the mean of the training rollouts within 0.5 M samples
    before it; NaN where the run has none."""
    have = [r for r in rows if r["timesteps"] <= samples + 25_000 and r.get(column) not in (None, "")]
    if not have:
        return float("nan")
    if column.startswith("eval/"):
        return float(have[-1][column])
    recent = [float(r[column]) for r in have if samples - 500_000 < r["timesteps"] <= samples]
    return float(np.nanmean(recent)) if recent and np.isfinite(recent).any() else float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--at", nargs="+", type=float, required=True, help="sample marks [millions]")
    parser.add_argument("--columns", nargs="+", default=DEFAULT_COLUMNS)
    args = parser.parse_args()
    curves = {run.name: load(run) for run in args.runs}
    print("| run | samples | " + " | ".join(args.columns) + " |")
    print("|---|---|" + "---|" * len(args.columns))
    for mark in args.at:
        for name, rows in curves.items():
            if not rows or rows[-1]["timesteps"] < mark * 1e6 * 0.99:
                continue  # the run has not got there
            cells = [value_at(rows, c, mark * 1e6) for c in args.columns]
            print(f"| {name} | {mark:g} M | " + " | ".join(f"{v:.3f}" for v in cells) + " |")


if __name__ == "__main__":
    main()
