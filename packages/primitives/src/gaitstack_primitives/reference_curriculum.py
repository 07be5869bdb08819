"""How far a reference curriculum (``env.imitation.blend_from``) has come: the blend weight over training.

The weight is ``w = clip(progress / blend_samples, 0, 1)``, where ``progress`` [samples] counts the
training samples from ``blend_start`` on; with ``blend_gate`` only those collected while the last held-out
evaluation fell in at most that share of its episodes count (the curriculum waits for the policy). The
environments play ``(1 - w) blend_from + w reference`` (``LocomotionBatch.set_blend``). ``state()`` is what a
resumable training state keeps, so that a resumed run goes on where it stopped.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gaitstack_primitives.env_params import ImitationParams


class ReferenceCurriculum:
    def __init__(self, params: ImitationParams, timesteps: int, saved: dict[str, Any] | None = None) -> None:
        """At ``timesteps`` training samples; ``saved``: a resumed run's ``state()`` (None: the schedule's
        position, ``timesteps - blend_start``, with the gate open)."""
        self.p = params
        self.progress = int(saved["progress"]) if saved else max(timesteps - params.blend_start, 0)
        self.open = bool(saved["open"]) if saved else True
        self._last = timesteps

    @property
    def weight(self) -> float:
        return float(np.clip(self.progress / self.p.blend_samples, 0.0, 1.0))

    def advance(self, timesteps: int) -> float:
        """The weight at ``timesteps``: the samples since the last call count if the gate is open."""
        if self.open and timesteps >= self.p.blend_start:
            self.progress += timesteps - max(self._last, self.p.blend_start)
        self._last = timesteps
        return self.weight

    def judge(self, fell_share: float) -> None:
        """A held-out evaluation's fall share opens or closes the gate (no gate: always open)."""
        self.open = self.p.blend_gate is None or fell_share <= self.p.blend_gate

    def state(self) -> dict[str, Any]:
        return {"progress": int(self.progress), "open": self.open, "weight": self.weight}
