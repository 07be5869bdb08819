"""The run folder: what ran (manifest.toml, run.json), metrics.json, timeseries.npz, plots, video.

``manifest.toml`` is the *effective* manifest, overrides applied (``gaitstack run RUN/manifest.toml``
reproduces the run); with overrides the file as written is kept as ``manifest.original.toml``.
``run.json`` records the command line, the overrides, the seed, the source file and the version of
every loaded plugin, Python and MuJoCo.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from gaitstack.errors import GaitstackError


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
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise GaitstackError(
            f"cannot create the run folder: {exc.strerror or exc}",
            where=str(path),
            fix="Pass --out a folder you can write (the default is runs/<name>-<time>/)",
        ) from None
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


COMMAND_LINE: list[str] | None = None
"""The CLI invocation that started this process's runs (set by ``gaitstack.cli.main``); None: sys.argv."""


def write_run_record(run_dir: Path, manifest: Any) -> dict[str, Path]:
    """manifest.toml (effective), manifest.original.toml (with overrides), run.json; returns the files."""
    import platform
    import sys

    import tomli_w

    files: dict[str, Path] = {}
    effective = run_dir / "manifest.toml"
    if manifest.overrides or not manifest.text:
        header = (
            f"# effective manifest of this run: {manifest.source or 'text'} with overrides "
            f"{json.dumps(_jsonable(manifest.overrides))}\n# `gaitstack run <this file>` reproduces it\n"
        )
        effective.write_text(header + tomli_w.dumps(_toml_safe(manifest.raw)))
        if manifest.text:
            (run_dir / "manifest.original.toml").write_text(manifest.text)
            files["manifest_original"] = run_dir / "manifest.original.toml"
    else:
        effective.write_text(manifest.text)
    files["manifest"] = effective
    from gaitstack.plugin_manager import get_plugin_manager

    try:
        import mujoco

        mujoco_version = mujoco.__version__
    except Exception:  # pragma: no cover - MuJoCo is a dependency
        mujoco_version = None
    record = {
        "command": COMMAND_LINE if COMMAND_LINE is not None else sys.argv,
        "source": str(manifest.source) if manifest.source else None,
        "overrides": _jsonable(manifest.overrides),
        "seed": manifest.model.seed,
        "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "python": platform.python_version(),
        "mujoco": mujoco_version,
        "plugins": [
            {"name": i.name, "distribution": i.distribution, "version": i.version, "status": i.status}
            for i in get_plugin_manager().plugins()
        ],
    }
    (run_dir / "run.json").write_text(json.dumps(record, indent=2) + "\n")
    files["run"] = run_dir / "run.json"
    return files


def _toml_safe(value: Any) -> Any:
    """TOML has no null: drop None values (an unset optional key is the same as a missing one)."""
    if isinstance(value, dict):
        return {k: _toml_safe(v) for k, v in value.items() if v is not None}
    if isinstance(value, list):
        return [_toml_safe(v) for v in value if v is not None]
    return value
