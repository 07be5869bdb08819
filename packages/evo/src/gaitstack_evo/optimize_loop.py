"""Run an ask/tell optimiser against a cost function within an evaluation budget."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np


@dataclass
class OptimizationResult:
    best_x: np.ndarray
    best_cost: float
    evaluations: int
    history: list[float] = field(default_factory=list)  # best cost after each tell


def optimize(optimizer, cost: Callable[[np.ndarray], float], budget: int,
             evaluate_batch: Callable[[Callable, np.ndarray], np.ndarray] | None = None) -> OptimizationResult:
    """Ask, evaluate (``evaluate_batch(cost, xs)``, default in this process), tell, until ``budget``
    evaluations are spent or the optimiser is done."""
    history = []
    run = evaluate_batch or (lambda f, xs: np.array([f(x) for x in xs]))
    while optimizer.evaluations < budget and not optimizer.done:
        xs = optimizer.ask()
        if len(xs) == 0:
            break
        xs = xs[: max(budget - optimizer.evaluations, 1)]
        optimizer.tell(xs, run(cost, xs))
        history.append(optimizer.best_cost)
    if hasattr(optimizer, "close"):
        optimizer.close()
    return OptimizationResult(np.asarray(optimizer.best_x), optimizer.best_cost, optimizer.evaluations, history)
