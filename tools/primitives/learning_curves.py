"""Learning curves of several train-primitive runs on one figure (the reward-machine ablation), from
their checkpoint state or exported learning_curve.csv.

    uv run python tools/primitives/learning_curves.py results/primitives/train-aliengo-trot \
        results/primitives/train-aliengo-free --out results/primitives/learning_curves.png
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from gaitstack_primitives.learning_curve_csv import read_learning_curve
from gaitstack_primitives.training_plots import plot_learning_curve


def load(run: Path) -> list[dict]:
    """A run's curve: a training state's learning_curve.csv.gz (run/, run/state, run/checkpoint), an
    older state.json that carries it inline, or an exported learning_curve.csv."""
    for folder in (run, run / "state", run / "checkpoint"):
        if (folder / "learning_curve.csv.gz").is_file():
            return read_learning_curve(folder / "learning_curve.csv.gz")
        state = folder / "state.json"
        if state.is_file() and "curve" in json.loads(state.read_text()):
            return json.loads(state.read_text())["curve"]
    for path in run.rglob("learning_curve.csv"):
        return read_learning_curve(path)
    raise FileNotFoundError(f"no learning curve under {run}")


def smooth(rows: list[dict], k: int = 20) -> list[dict]:
    out = []
    for i in range(0, len(rows), k):
        w = rows[i : i + k]
        out.append(
            {key: float(np.nanmean([r.get(key, np.nan) for r in w])) for key in w[-1]}
            | {"timesteps": w[-1]["timesteps"]}
        )
    return out


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--smooth", type=int, default=20, help="rollouts averaged per point")
    parser.add_argument("--robot", default="aliengo", help="robot named in the title")
    args = parser.parse_args()
    curves = {run.name.removeprefix("train-"): smooth(load(run), args.smooth) for run in args.runs}
    plot_learning_curve(
        curves, args.out, title=f"PPO learning curves ({args.robot}), means of {args.smooth} rollouts", window=1
    )
    print("| run | samples | mean reward / step (last 5 %) | episode length [s] | share of falls |")
    print("|---|---|---|---|---|")
    for name, rows in curves.items():
        tail = rows[-max(len(rows) // 20, 1) :]
        print(
            f"| {name} | {int(rows[-1]['timesteps'])} | {np.nanmean([r['mean_step_reward'] for r in tail]):.2f} | "
            f"{np.nanmean([r['ep_length_s'] for r in tail]):.2f} | {np.nanmean([r['fell_share'] for r in tail]):.2f} |"
        )


if __name__ == "__main__":
    main()
