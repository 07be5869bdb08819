"""Registers the optimisers: ga, cma-es, nelder-mead, random-search."""

from __future__ import annotations

import gaitstack

from gaitstack_evo.optimizers import OPTIMIZERS

SUMMARIES = {
    "random-search": "Uniform random samples in the bounds",
    "ga": "Genetic algorithm: elitism, tournaments, uniform crossover, Gaussian mutation, gene bounds",
    "cma-es": "CMA-ES (pycma) with bounds",
    "nelder-mead": "Nelder-Mead (scipy) with bounds, explicit initial simplex, optional re-evaluation",
}


@gaitstack.hookimpl
def gaitstack_optimizers():
    for name, (cls, params) in OPTIMIZERS.items():
        yield gaitstack.OptimizerSpec(name, SUMMARIES[name], factory=cls, params=params)


@gaitstack.hookimpl
def gaitstack_controllers():
    from gaitstack_evo.clock_gait import ClockGait, ClockGaitParams

    yield gaitstack.ControllerSpec("rhex-clock", "RHex alternating-tripod clock gait (8 parameters), hip PD",
                                   ClockGait, ClockGaitParams)
