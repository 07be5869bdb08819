"""Open-loop vs closed-loop CTRNN gaits across the friction sweep and wavy terrain, from the result
folders of evolve-gait runs (their sweep.json and metrics.json).

    uv run python tools/evo/generalisation_report.py results/evo/evolve-ctrnn-quadruped \
        results/evo/evolve-ctrnn-quadruped-closed-loop --out results/evo/quadruped-generalisation.png

Prints a Markdown table (distance, straightness and falls per ground for each run, and a summary
row: frictions walked >= 0.5 m forward without a fall) and writes the comparison plot.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from gaitstack_evo.evolve_plots import plot_sweep


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--walked", type=float, default=0.5, help="forward distance that counts as walking [m]")
    args = parser.parse_args()
    sweeps, labels, trains = {}, [], set()
    for run in args.runs:
        metrics = json.loads((run / "metrics.json").read_text())
        label = (
            f"{'closed' if metrics['closed_loop'] else 'open'} loop, trained on mu = "
            f"{', '.join(f'{m:g}' for m in metrics['train_frictions'])}"
        )
        sweeps[label] = json.loads((run / "sweep.json").read_text())
        labels.append(label)
        trains |= set(metrics["train_frictions"])
    plot_sweep(sweeps, args.out, train=sorted(trains), title="CTRNN gaits evaluated unchanged across frictions")
    grounds = [s["ground"] for s in next(iter(sweeps.values()))]
    head = "| ground | " + " | ".join(f"{lab}: distance [m] / straightness / fell" for lab in labels) + " |"
    print(head)
    print("|---|" + "---|" * len(labels))
    for i, g in enumerate(grounds):
        cells = []
        for lab in labels:
            s = sweeps[lab][i]
            cells.append(f"{s['distance']:.2f} / {s['straightness']:.2f} / {'yes' if s['fell'] else 'no'}")
        print(f"| {g} | " + " | ".join(cells) + " |")
    cells = []
    for lab in labels:
        flat = [s for s in sweeps[lab] if not s["waves"]]
        ok = sum(s["distance"] >= args.walked and not s["fell"] for s in flat)
        falls = sum(s["fell"] for s in flat)
        cells.append(f"walks (>= {args.walked} m, no fall) on {ok}/{len(flat)} frictions, falls on {falls}")
    print("| **summary** | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
