"""Registers the optimisers (ga, cma-es, nelder-mead, random-search), the controllers
(rhex-clock, ctrnn-oscillator), the tasks (evolve-gait, tune-gait, walk-forward) and the
``gaitstack evolve`` / ``gaitstack tune`` commands."""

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
    from gaitstack_evo.ctrnn_gait import CTRNNGait, CTRNNGaitParams

    yield gaitstack.ControllerSpec(
        "rhex-clock", "RHex alternating-tripod clock gait (8 parameters), hip PD", ClockGait, ClockGaitParams
    )
    yield gaitstack.ControllerSpec(
        "ctrnn-oscillator",
        "6-neuron CTRNN setting per-leg sine oscillators (open or closed loop)",
        CTRNNGait,
        CTRNNGaitParams,
    )


@gaitstack.hookimpl
def gaitstack_tasks():
    from gaitstack_evo.evolve_job import EvolveGait, EvolveGaitParams
    from gaitstack_evo.tune_job import TuneGait, TuneGaitParams
    from gaitstack_evo.walk_forward_task import WalkForward, WalkForwardParams

    yield gaitstack.TaskSpec(
        "evolve-gait",
        "Long job: evolve a CTRNN gait, then sweep frictions and wavy terrain",
        EvolveGait,
        EvolveGaitParams,
    )
    yield gaitstack.TaskSpec(
        "tune-gait", "Long job: tune the rhex clock gait by automated corridor trials", TuneGait, TuneGaitParams
    )
    yield gaitstack.TaskSpec(
        "walk-forward", "Zero command; success if the robot walks min_distance along +x", WalkForward, WalkForwardParams
    )


@gaitstack.hookimpl
def gaitstack_cli(app):
    from gaitstack import add_job_command

    add_job_command(
        app,
        "evolve",
        ("evolve-gait",),
        "Evolve a gait (task evolve-gait): progress, checkpoint per generation, resume after a kill, result folder.",
    )
    add_job_command(
        app,
        "tune",
        ("tune-gait",),
        "Tune a gait (task tune-gait): progress, checkpoint per trial, resume after a kill, result folder.",
    )
