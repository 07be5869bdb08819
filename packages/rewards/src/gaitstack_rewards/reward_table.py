"""A weight table over registered reward terms: R = sum_i w_i r_i, each term kept for logging."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from gaitstack import GaitstackError, get_registry
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from gaitstack_rewards.reward_batch import RewardBatch


class TermEntry(BaseModel):
    model_config = ConfigDict(extra="forbid")
    weight: float | None = Field(None, description="multiplies the term; default: the term's own")
    params: dict[str, Any] = Field(default_factory=dict)


@dataclass
class RewardTable:
    terms: dict[str, Any]  # name -> callable(batch) -> (B,)
    weights: dict[str, float]

    @classmethod
    def from_config(cls, table: dict[str, float | dict], where: str = "rewards") -> RewardTable:
        """``{"lin_vel_xy_tracking": 10.0, "imitation_shaping": {"weight": 1.0, "params": {"gamma": 0.98}}}``."""
        specs = get_registry().specs("reward_terms")
        terms, weights = {}, {}
        for name, entry in table.items():
            if name not in specs:
                from gaitstack import RegistryError

                raise RegistryError(
                    f"unknown reward term '{name}'",
                    where=f"{where}.{name}",
                    choices=specs,
                    got=name,
                    fix="Run 'gaitstack components reward_terms' to list them",
                )
            spec = specs[name]
            try:
                parsed = TermEntry(weight=entry) if isinstance(entry, (int, float)) else TermEntry.model_validate(entry)
                params = spec.params.model_validate(parsed.params)
            except ValidationError as exc:
                err = exc.errors()[0]
                loc = ".".join(str(p) for p in err["loc"])
                raise GaitstackError(err["msg"], where=f"{where}.{name}.{loc}") from None
            terms[name] = spec.factory(params)
            weights[name] = spec.default_weight if parsed.weight is None else parsed.weight
        return cls(terms, weights)

    def __call__(self, batch: RewardBatch) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Total reward (B,) and the weighted value of each term (B,), for logging as reward/<term>."""
        parts = {name: self.weights[name] * np.asarray(fn(batch), dtype=float) for name, fn in self.terms.items()}
        total = np.sum(list(parts.values()), axis=0) if parts else np.zeros(batch.size)
        return total, parts
