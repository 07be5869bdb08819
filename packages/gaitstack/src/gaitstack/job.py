"""Long jobs: training, evolution, tuning. A job is a task whose factory returns a :class:`Job`.

A job runs instead of the control loop: ``gaitstack run MANIFEST`` (or ``gaitstack train|tune|evolve``)
calls :meth:`Job.run_job` with a :class:`JobContext`. A job writes its result folder (best
parameters, history, plots, checkpoint) into ``context.out_dir``, which defaults to
``runs/<manifest name>/`` *without* a time stamp, so that running the same command again after a
kill resumes from the checkpoint there (``--fresh`` starts over).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gaitstack.manifest import Manifest


@dataclass(frozen=True)
class JobContext:
    """manifest: the validated manifest; out_dir: result folder; budget: evaluation (or sample)
    budget overriding the manifest's full one (quick runs), None = the manifest's; resume: continue
    from a checkpoint in out_dir; progress: show a progress bar."""

    manifest: Manifest
    out_dir: Path
    budget: int | None = None
    resume: bool = True
    progress: bool = False


class Job(ABC):
    @abstractmethod
    def run_job(self, context: JobContext) -> dict[str, Any]:
        """Run to the end of the budget; return metrics (also written to out_dir/metrics.json)."""


def is_job(manifest: Manifest) -> bool:
    """Whether the manifest's task is a long job rather than a control-loop task."""
    factory = manifest.task.spec.factory
    return isinstance(factory, type) and issubclass(factory, Job)
