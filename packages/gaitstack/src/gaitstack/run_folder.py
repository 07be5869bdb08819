"""The run folder: manifest copy, metrics.json, timeseries.npz, plots, optional video."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np


def new_run_dir(name: str, root: Path | str = "runs", out: Path | str | None = None) -> Path:
    """``out`` if given, else ``runs/<name>-<YYYYmmdd-HHMMSS>/`` (suffixed if it exists)."""
    if out is not None:
        path = Path(out)
    else:
        stamp = time.strftime("%Y%m%d-%H%M%S")
        path = Path(root) / f"{name}-{stamp}"
        k = 1
        while path.exists():
            path = Path(root) / f"{name}-{stamp}-{k}"
            k += 1
    path.mkdir(parents=True, exist_ok=True)
    return path


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    return value


def write_metrics(path: Path, metrics: dict[str, Any]) -> None:
    """Write metrics.json atomically (stable keys, sorted; non-finite floats become null)."""
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(_jsonable(metrics), indent=2, sort_keys=True) + "\n")
    tmp.replace(path)
