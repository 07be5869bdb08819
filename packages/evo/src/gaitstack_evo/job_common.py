"""What the evolve and tune jobs share: the optimiser reference, its resolution, progress, plots."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from gaitstack.errors import GaitstackError
from pydantic import BaseModel, ConfigDict, Field, ValidationError
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from gaitstack_evo.bounds import Bounds


class OptimizerRef(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field("ga", description="registered optimiser: ga, cma-es, nelder-mead, random-search")
    params: dict[str, Any] = Field(default_factory=dict, description="the optimiser's parameters")


def build_optimizer(ref: OptimizerRef, bounds: Bounds, seed: int, where: str = "task.params.optimizer",
                    defaults: dict[str, Any] | None = None):
    """The registered optimiser ``ref.name`` with validated params (``defaults`` fill unset keys)."""
    from gaitstack.registry import get_registry

    spec = get_registry().get("optimizers", ref.name, where=f"{where}.name")
    try:
        params = spec.params.model_validate({**(defaults or {}), **ref.params})
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(p) for p in err["loc"])
        raise GaitstackError(f"{err['msg']} (got {err.get('input')!r})", where=f"{where}.params.{loc}",
                             choices=list(spec.params.model_fields)) from None
    return spec.factory(params, bounds, np.random.default_rng(seed))


def fingerprint(manifest, budget: int) -> str:
    """What a checkpoint must have been written by: every validated setting (overrides included)
    and the budget."""
    import json

    parts = {"manifest": manifest.model.model_dump(mode="json"), "robot": manifest.robot.params.model_dump(mode="json"),
             "controller": manifest.controller.params.model_dump(mode="json"),
             "task": manifest.task.params.model_dump(mode="json"), "budget": budget}
    return json.dumps(parts, sort_keys=True)


class JobProgress:
    """A rich progress bar over evaluations (or one line per round when not shown)."""

    def __init__(self, title: str, total: int, show: bool) -> None:
        self.show, self.total, self.start = show, total, time.perf_counter()
        self.progress = None
        if show:
            self.progress = Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                                     TextColumn("{task.fields[status]}"), TimeElapsedColumn(), TimeRemainingColumn(),
                                     transient=False)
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


