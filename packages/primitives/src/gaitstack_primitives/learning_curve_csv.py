"""A primitive's ``learning_curve.csv``: one row per PPO rollout (timesteps, mean reward per step,
episode return and length, share of falls, per-term episode sums, action std). Written by
``train-primitive``, read back to fine-tune from a library primitive and by the learning-curve tools."""

from __future__ import annotations

import csv
from pathlib import Path


def write_learning_curve(rows: list[dict], path: Path) -> None:
    """Rows (dicts) to CSV, every key a column in first-seen order (a resumed lineage may add
    columns, e.g. action_std; cells a row lacks stay empty); floats with 6 significant digits."""
    fields = list(dict.fromkeys(k for row in rows for k in row))
    with path.open("w", newline="") as f:
        if not rows:
            return
        writer = csv.DictWriter(f, fieldnames=fields)
        writer.writeheader()
        writer.writerows({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()} for row in rows)


def read_learning_curve(path: Path) -> list[dict]:
    """The rows of a learning_curve.csv: ``timesteps`` int, every other cell float; empty cells
    (a column the row's run did not log) are left out of the row."""
    with path.open(newline="") as f:
        return [{k: (int(float(v)) if k == "timesteps" else float(v)) for k, v in row.items() if v != ""}
                for row in csv.DictReader(f)]
