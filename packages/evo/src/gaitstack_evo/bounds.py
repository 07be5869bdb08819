"""Box bounds of a search space, checked once."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from gaitstack import GaitstackError


@dataclass(frozen=True)
class Bounds:
    lower: np.ndarray  # (d,)
    upper: np.ndarray  # (d,)

    @classmethod
    def of(cls, lower, upper, where: str = "bounds") -> Bounds:
        lo, hi = np.asarray(lower, dtype=float).ravel(), np.asarray(upper, dtype=float).ravel()
        if lo.shape != hi.shape:
            raise GaitstackError(f"lower has {lo.size} entries, upper {hi.size}", where=where)
        bad = np.flatnonzero(lo > hi)
        if bad.size:
            i = int(bad[0])
            raise GaitstackError(
                f"lower > upper for gene {i} ({lo[i]} > {hi[i]})",
                where=f"{where}[{i}]",
                fix="Swap or correct the two values",
            )
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise GaitstackError("bounds must be finite", where=where)
        return cls(lo, hi)

    @property
    def dim(self) -> int:
        return self.lower.size

    @property
    def span(self) -> np.ndarray:
        return self.upper - self.lower

    def clip(self, x: np.ndarray) -> np.ndarray:
        return np.clip(x, self.lower, self.upper)

    def check(self, x: np.ndarray, where: str = "genotype") -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.shape[-1] != self.dim:
            raise GaitstackError(
                f"genotype of length {x.shape[-1]}, the search space has {self.dim} genes", where=where
            )
        return x
