"""Markdown table of `gaitstack eval` results (eval.json of each folder), one row per primitive.

uv run python tools/primitives/eval_table.py results/primitives/eval-aliengo-*
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np


def row(folder: Path) -> str:
    data = json.loads((folder / "eval.json").read_text())
    s, episodes = data["summary"], data["episodes"]
    heading = [abs(e["heading_change_rad"]) for e in episodes if e.get("heading_change_rad") is not None]
    own = s.get("automaton", "-")
    windows = " / ".join(
        f"{s[k]:.2f}" for k in ("follow_share/trot", "follow_share/bound", "follow_share/pace") if k in s
    )
    heading_text = f"{np.mean(heading):.2f}" if heading else "-"  # older evals did not record it
    return (
        f"| {folder.name.removeprefix('eval-')} | {s['episodes']} | {s['falls']} | "
        f"{s['mean_vx_error']:.3f} ({s['max_vx_error']:.3f}) | "
        f"{s['mean_lateral_drift_m']:.2f} ({s['max_lateral_drift_m']:.2f}) | {heading_text} | {own} | {windows} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+", type=Path, help="gaitstack eval output folders")
    args = parser.parse_args()
    print(
        "| primitive | episodes | falls | mean (max) abs vx error [m/s] | mean (max) lateral drift [m] | "
        "mean abs heading change [rad] | automaton | windows following trot / bound / pace |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for folder in args.folders:
        if (folder / "eval.json").is_file():
            print(row(folder))


if __name__ == "__main__":
    main()
