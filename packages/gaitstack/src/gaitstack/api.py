"""The Python API: load a manifest, build the stack, run it, get the metrics back.

>>> import gaitstack
>>> manifest = gaitstack.load_manifest("integration/manifests/quickstart.toml",
...                                    overrides={"task.params.duration": 2.0})
>>> result = gaitstack.build(manifest).run(write=False)
>>> result.metrics["fell"]
False
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

from gaitstack import manifest as _manifest
from gaitstack.errors import ManifestError
from gaitstack.manifest import Manifest
from gaitstack.stack import RunResult, Stack
from gaitstack.text_files import read_utf8


def apply_overrides(raw: dict[str, Any], overrides: dict[str, Any] | None) -> dict[str, Any]:
    """Set dotted keys (``"controller.params.kp_scale"``) in a parsed manifest (copied)."""
    if not overrides:
        return raw
    out = copy.deepcopy(raw)
    for dotted, value in overrides.items():
        node = out
        parts = dotted.split(".")
        for part in parts[:-1]:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise ManifestError(f"cannot set '{dotted}': '{part}' is not a table", where="overrides")
            node = child
        node[parts[-1]] = value
    return out


def load_manifest(path: str | Path, overrides: dict[str, Any] | None = None) -> Manifest:
    """Read and validate a manifest file, with optional dotted-key overrides."""
    if not overrides:
        return _manifest.load_manifest(path)
    path = Path(path)
    if not path.is_file():
        return _manifest.load_manifest(path)  # raises the missing-file error
    text = read_utf8(path, "manifest")
    raw = apply_overrides(_manifest.parse_toml(text, str(path)), overrides)
    return _manifest.validate_manifest(raw, source=str(path), text=text, path=path, overrides=overrides)


def loads_manifest(text: str, overrides: dict[str, Any] | None = None) -> Manifest:
    """Validate a manifest given as TOML text."""
    raw = apply_overrides(_manifest.parse_toml(text), overrides)
    return _manifest.validate_manifest(raw, text=text, overrides=overrides)


def build(manifest: Manifest | str | Path) -> Stack:
    """Assemble the stack a manifest describes."""
    if not isinstance(manifest, Manifest):
        manifest = load_manifest(manifest)
    return Stack.from_manifest(manifest)


def run(
    manifest: Manifest | str | Path,
    *,
    out: str | Path | None = None,
    write: bool = True,
    progress: bool = False,
    overrides: dict[str, Any] | None = None,
) -> RunResult:
    """Load (if a path), build and run; returns the metrics, recording and run folder."""
    if not isinstance(manifest, Manifest):
        manifest = load_manifest(manifest, overrides)
    return build(manifest).run(out, write=write, progress=progress)


def run_job(
    manifest: Manifest | str | Path,
    *,
    out: str | Path | None = None,
    budget: int | None = None,
    resume: bool = True,
    progress: bool = False,
    overrides: dict[str, Any] | None = None,
    runs_root: str | Path = "runs",
    expect: tuple[str, ...] = (),
) -> dict[str, Any]:
    """Run a manifest whose task is a long job (evolve-gait, tune-gait, train-primitive, ...); see
    :mod:`gaitstack.job`. ``expect`` names the task kinds a command accepts (``gaitstack tune``
    refuses an evolve manifest)."""
    from gaitstack.errors import GaitstackError
    from gaitstack.job import Job, JobContext, is_job
    from gaitstack.run_folder import write_metrics, write_run_record

    if not isinstance(manifest, Manifest):
        manifest = load_manifest(manifest, overrides)
    task = manifest.task.spec.name
    if not is_job(manifest) or (expect and task not in expect):
        raise GaitstackError(
            f"task '{task}' is not {'one of ' + ', '.join(expect) if expect else 'a long job'}",
            where="task.name",
            choices=list(expect) or None,
            fix="Use `gaitstack run` for control-loop tasks, or the command that matches the task",
        )
    job = manifest.task.spec.factory(manifest.task.params)
    assert isinstance(job, Job)
    out_dir = Path(out) if out is not None else Path(runs_root) / manifest.name
    from gaitstack.run_lock import check_out_folder, exclusive

    check_out_folder(out_dir)
    with exclusive(out_dir):
        write_run_record(out_dir, manifest)
        metrics = job.run_job(JobContext(manifest, out_dir, budget, resume, progress))
        metrics.setdefault("name", manifest.name)
        metrics.setdefault("task_name", task)
        write_metrics(out_dir / "metrics.json", metrics)
    metrics["out_dir"] = str(out_dir)
    return metrics
