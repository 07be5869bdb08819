"""Run an ask/tell optimiser against a cost within an evaluation budget, optionally checkpointed.

:func:`optimize` is the plain loop (a cost function of the genes). :func:`optimize_logged` is the
one long jobs use: evaluations go through ``evaluate([(index, x), ...]) -> [(cost, info), ...]``
(an executor underneath), every round is logged and checkpointed, and a resumed run replays the
log (see :mod:`gaitstack_evo.evaluation_log`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gaitstack_evo.evaluation_log import EvaluationLog

Evaluate = Callable[[list[tuple[int, np.ndarray]]], list[tuple[float, dict[str, Any]]]]


@dataclass
class OptimizationResult:
    best_x: np.ndarray
    best_cost: float
    evaluations: int
    history: list[float] = field(default_factory=list)  # best cost after each tell
    replayed: int = 0  # evaluations taken from a checkpoint instead of being run


def optimize_logged(
    optimizer,
    evaluate: Evaluate,
    budget: int,
    log: EvaluationLog | None = None,
    checkpoint: Path | None = None,
    on_round: Callable[[int, OptimizationResult, list[dict[str, Any]]], None] | None = None,
) -> OptimizationResult:
    """Ask, evaluate what the log does not already hold, tell, log, checkpoint; until ``budget``
    evaluations are spent or the optimiser is done. ``on_round(evaluations, partial, new_entries)``
    reports progress."""
    log = log or EvaluationLog("")
    result = OptimizationResult(np.zeros(0), float("inf"), 0)
    try:
        while optimizer.evaluations < budget and not optimizer.done:
            xs = optimizer.ask()
            if len(xs) == 0:
                break
            xs = xs[: max(budget - optimizer.evaluations, 1)]
            start = optimizer.evaluations
            entries: list[dict[str, Any] | None] = [log.cached(start + i, x) for i, x in enumerate(xs)]
            todo = [(start + i, x) for i, (x, e) in enumerate(zip(xs, entries)) if e is None]
            result.replayed += len(xs) - len(todo)
            fresh = iter(evaluate(todo)) if todo else iter(())
            new = []
            for i, x in enumerate(xs):
                if entries[i] is None:
                    cost, info = next(fresh)
                    entries[i] = {"x": [float(v) for v in x], "cost": float(cost), "info": info}
                    new.append(entries[i])
                    if start + i >= len(log.entries):
                        log.entries.append(entries[i])
            optimizer.tell(xs, np.array([e["cost"] for e in entries]))
            result.history.append(optimizer.best_cost)
            if new:
                log.rounds.append(optimizer.evaluations)
                if checkpoint is not None:
                    log.save(checkpoint)
            result.best_x, result.best_cost = np.asarray(optimizer.best_x), optimizer.best_cost
            result.evaluations = optimizer.evaluations
            if on_round is not None:
                on_round(optimizer.evaluations, result, new)
    finally:
        if hasattr(optimizer, "close"):
            optimizer.close()
    result.best_x, result.best_cost = np.asarray(optimizer.best_x), optimizer.best_cost
    result.evaluations = optimizer.evaluations
    return result


def optimize(
    optimizer,
    cost: Callable[[np.ndarray], float],
    budget: int,
    evaluate_batch: Callable[[Callable, np.ndarray], np.ndarray] | None = None,
) -> OptimizationResult:
    """Ask, evaluate (``evaluate_batch(cost, xs)``, default in this process), tell, until ``budget``
    evaluations are spent or the optimiser is done."""
    run = evaluate_batch or (lambda f, xs: np.array([f(x) for x in xs]))

    def evaluate(items):
        costs = run(cost, np.array([x for _, x in items]))
        return [(float(c), {}) for c in costs]

    return optimize_logged(optimizer, evaluate, budget)
