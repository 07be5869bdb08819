"""The evaluation log of an optimisation run: its checkpoint, and how a killed run resumes.

Every evaluation (genes x, cost, extra figures) is appended in the order the optimiser asked for
it, and the log is written atomically (temporary file + ``os.replace``) after every ask/tell round,
i.e. per generation or per trial. To resume, the optimiser is rebuilt with the same seed and the
run *replays*: each asked point whose index is in the log, and which equals the logged genes, gets
the logged cost without being evaluated again. Optimisers here are deterministic given their seed
and the costs they are told, so the replay restores their exact state: this works the same for
the GA, CMA-ES, random search and scipy's Nelder-Mead (whose state lives inside a running scipy
call and cannot be pickled). Trials that draw random numbers seed them from the evaluation index,
so the resumed run continues exactly as an unbroken one would.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from gaitstack import GaitstackError


@dataclass
class EvaluationLog:
    fingerprint: str  # the manifest text + budget that produced it; a mismatch refuses to resume
    entries: list[dict[str, Any]] = field(default_factory=list)  # {"x": [...], "cost": c, "info": {...}}
    rounds: list[int] = field(default_factory=list)  # evaluations at the end of each ask/tell round

    @classmethod
    def load_or_new(cls, path: Path, fingerprint: str, resume: bool) -> EvaluationLog:
        if resume and path.is_file():
            raw = json.loads(path.read_text())
            if raw.get("fingerprint") != fingerprint:
                raise GaitstackError(
                    f"the checkpoint {path} was written by a different manifest, seed or budget",
                    where=str(path),
                    fix="Pass --fresh to start over, or use another --out folder",
                )
            return cls(fingerprint, raw["entries"], raw.get("rounds", []))
        return cls(fingerprint)

    def save(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(path.suffix + ".tmp")
        tmp.write_text(json.dumps({"fingerprint": self.fingerprint, "entries": self.entries, "rounds": self.rounds}))
        os.replace(tmp, path)

    def cached(self, index: int, x: np.ndarray) -> dict[str, Any] | None:
        if index >= len(self.entries):
            return None
        entry = self.entries[index]
        if not np.allclose(entry["x"], x, rtol=0, atol=1e-12):
            raise GaitstackError(
                f"resuming: evaluation {index} asks for other genes than the checkpoint holds "
                "(the optimiser or code changed since it was written)",
                where="checkpoint",
                fix="Pass --fresh to start over",
            )
        return entry
