"""What the evolve and tune jobs share: the optimiser reference, its resolution, progress, plots."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from gaitstack import component_ref
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from gaitstack_evo.bounds import Bounds

OptimizerRef = component_ref("optimizers")
"""A registered optimiser (ga, cma-es, nelder-mead, random-search) and its params; resolved and
validated with the manifest (phase 2)."""


def build_optimizer(
    ref: OptimizerRef,
    bounds: Bounds,
    seed: int,
    where: str = "task.params.optimizer",
    defaults: dict[str, Any] | None = None,
):
    """The registered optimiser ``ref`` with validated params (``defaults`` fill keys the manifest
    leaves unset, e.g. the tuner's start x0)."""
    if defaults:
        fields = ref.spec.params.model_fields
        ref.resolve(where, defaults={k: v for k, v in defaults.items() if k in fields})
    return ref.build(bounds, np.random.default_rng(seed))


def fingerprint(manifest, budget: int) -> str:
    """What a checkpoint must have been written by: every validated setting (overrides included)
    and the budget."""
    import json

    parts = {
        "manifest": manifest.model.model_dump(mode="json"),
        "robot": manifest.robot.params.model_dump(mode="json"),
        "controller": manifest.controller.params.model_dump(mode="json"),
        "task": manifest.task.params.model_dump(mode="json"),
        "budget": budget,
    }
    return json.dumps(parts, sort_keys=True)


class JobProgress:
    """A rich progress bar over evaluations (or one line per round when not shown)."""

    def __init__(self, title: str, total: int, show: bool) -> None:
        self.show, self.total, self.start = show, total, time.perf_counter()
        self.progress = None
        if show:
            self.progress = Progress(
                TextColumn("[bold]{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("{task.fields[status]}"),
                TimeElapsedColumn(),
                TimeRemainingColumn(),
                transient=False,
            )
            self.progress.start()
            self.task = self.progress.add_task(title, total=total, status="")

    def update(self, done: int, status: str) -> None:
        if self.progress is not None:
            self.progress.update(self.task, completed=min(done, self.total), status=status)

    def close(self) -> None:
        if self.progress is not None:
            self.progress.stop()

    @property
    def elapsed(self) -> float:
        return time.perf_counter() - self.start
