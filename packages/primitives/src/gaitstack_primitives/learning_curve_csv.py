"""A primitive's ``learning_curve.csv``: one row per PPO rollout (timesteps, mean reward per step,
episode return and length, share of falls, per-term episode sums, action std). Written by
``train-primitive``, read back to fine-tune from a library primitive and by the learning-curve tools."""

from __future__ import annotations

import csv
import gzip
import io
from pathlib import Path


def write_learning_curve(rows: list[dict], path: Path) -> None:
    """Rows (dicts) to CSV (gzip-compressed when ``path`` ends in .gz), every key a column in first-seen order (a resumed lineage may add
    columns, e.g. action_std; cells a row lacks stay empty); floats with 6 significant digits."""
    fields = list(dict.fromkeys(k for row in rows for k in row))
    text = io.StringIO(newline="")
    if rows:
        writer = csv.DictWriter(text, fieldnames=fields)
        writer.writeheader()
        writer.writerows({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()} for row in rows)
    data = text.getvalue().encode()
    path.write_bytes(gzip.compress(data, mtime=0) if path.suffix == ".gz" else data)


def read_learning_curve(path: Path) -> list[dict]:
    """The rows of a learning_curve.csv: ``timesteps`` int, every other cell float; empty cells
    (a column the row's run did not log) are left out of the row."""
    data = path.read_bytes()
    text = gzip.decompress(data).decode() if path.suffix == ".gz" else data.decode()
    return [
        {k: (int(float(v)) if k == "timesteps" else float(v)) for k, v in row.items() if v != ""}
        for row in csv.DictReader(io.StringIO(text, newline=""))
    ]
