"""``evolve-gait``: evolve the genotype of a ``ctrnn-oscillator`` controller, then measure how the
evolved gait generalises.

The manifest's robot and controller (its ``sensors``, joints, ranges) fix the genotype layout; the
task evolves it with a registered optimiser (default the GA, genes initialised from N(0, 4)) on
the training grounds, maximising the mean episode fitness over them (the optimiser minimises its
negative). Episodes run through an executor (local processes by default, Ray on request).
After the budget, the best genotype is evaluated unchanged on every friction of ``eval_frictions``
and on each wavy terrain of ``eval_waves``.

Result folder: ``checkpoint.json`` (evaluation log, resumable), ``best.json`` (genes, fitness,
controller params), ``best.toml`` (a manifest that replays the best gait with ``gaitstack run``),
``history.csv`` (per generation: best so far, median and best fitness, episodes that fell), ``sweep.json`` + ``sweep.md`` (distance,
straightness, falls per ground), ``fitness.png`` and ``sweep.png``.
"""

from __future__ import annotations

import csv
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from gaitstack import Job, JobContext, Params, RobotDescription
from pydantic import Field

from gaitstack_evo.ctrnn_gait import CTRNNGaitParams, initial_genotypes, layout_for
from gaitstack_evo.evaluation_log import EvaluationLog
from gaitstack_evo.executors import ExecutorParams, make_executor
from gaitstack_evo.gait_episode import (
    EpisodeParams,
    EpisodeRunner,
    Ground,
    WavesParams,
    friction_sweep,
)
from gaitstack_evo.job_common import JobProgress, OptimizerRef, build_optimizer, fingerprint
from gaitstack_evo.optimize_loop import optimize_logged


class EvolveGaitParams(Params):
    optimizer: OptimizerRef = Field(
        default_factory=lambda: OptimizerRef(name="ga", params={"popsize": 50}),
        description="registered optimiser and its params (GA by default)",
    )
    budget: int = Field(3000, ge=1, description="episodes of the full run (per training ground set)")
    episode: EpisodeParams = Field(default_factory=EpisodeParams, description="episode length, rates, fitness")
    train_frictions: list[float] = Field(
        [0.5], min_length=1, description="ground frictions evolved on (mean fitness over them)"
    )
    eval_frictions: list[float] = Field(default_factory=friction_sweep, description="the friction sweep")
    eval_waves: list[WavesParams] = Field(
        default_factory=lambda: [WavesParams()], description="wavy terrains of the generalisation test"
    )
    eval_friction_waves: float = Field(0.5, gt=0, description="friction of the wavy terrains")
    executor: ExecutorParams = Field(default_factory=ExecutorParams, description="where episodes run")


@dataclass
class GenotypeEvaluator:
    """Item (index, genes) -> (cost = -mean fitness, info) over the training grounds; picklable."""

    runner: EpisodeRunner
    grounds: tuple[Ground, ...]

    def __call__(self, item: tuple[int, np.ndarray]) -> tuple[float, dict[str, Any]]:
        results = [self.runner.run(item[1], g) for g in self.grounds]
        fitness = float(np.mean([r.fitness for r in results]))
        return -fitness, {
            "fitness": fitness,
            "distance": float(np.mean([r.distance for r in results])),
            "falls": int(sum(r.fell for r in results)),
        }


@dataclass
class GroundEvaluator:
    """Item (genes, ground) -> the episode result as a dict; picklable."""

    runner: EpisodeRunner

    def __call__(self, item: tuple[np.ndarray, Ground]) -> dict[str, Any]:
        return {
            "ground": item[1].label(),
            "friction": item[1].friction,
            "waves": item[1].waves is not None,
            **self.runner.run(item[0], item[1]).as_dict(),
        }


class EvolveGait(Job):
    def __init__(self, params: EvolveGaitParams) -> None:
        self.p = params

    def run_job(self, context: JobContext) -> dict[str, Any]:
        p, manifest, out = self.p, context.manifest, context.out_dir
        robot_folder = manifest.robot.spec.folder
        robot = RobotDescription.from_folder(robot_folder)
        controller_params = manifest.controller.params
        if not isinstance(controller_params, CTRNNGaitParams):
            from gaitstack import GaitstackError

            raise GaitstackError(
                f"evolve-gait evolves a ctrnn-oscillator, the manifest names '{manifest.controller.spec.name}'",
                where="controller.name",
                choices=["ctrnn-oscillator"],
            )
        layout = layout_for(robot, controller_params.sensors)
        bounds = layout.bounds()
        seed = manifest.model.seed
        budget = context.budget or p.budget
        optimizer = build_optimizer(p.optimizer, bounds, seed)
        if hasattr(optimizer, "population"):  # GA: the N(0, 4) initialisation, clipped to the bounds
            optimizer.population = initial_genotypes(layout, len(optimizer.population), np.random.default_rng(seed))
        runner = EpisodeRunner(str(robot_folder), controller_params, p.episode)
        grounds = tuple(Ground(mu) for mu in p.train_frictions)
        log = EvaluationLog.load_or_new(out / "checkpoint.json", fingerprint(manifest, budget), context.resume)
        bar = JobProgress(f"evolve {manifest.name}", budget, context.progress)
        generations: list[dict[str, float]] = []

        def on_round(done: int, partial, new: list[dict]) -> None:
            bar.update(done, f"best fitness {-partial.best_cost:.3f}")

        start = time.perf_counter()
        with make_executor(p.executor, GenotypeEvaluator(runner, grounds)) as executor:
            result = optimize_logged(optimizer, executor.map, budget, log, out / "checkpoint.json", on_round)
        bar.close()
        evolve_wall = time.perf_counter() - start
        # per-generation history from the log (complete after a resume too)
        bounds_r = [0, *log.rounds]
        best = -np.inf
        for a, b in zip(bounds_r[:-1], bounds_r[1:]):
            fit = np.array([e["info"].get("fitness", -e["cost"]) for e in log.entries[a:b]])
            if fit.size == 0:
                continue
            best = max(best, float(fit.max()))
            generations.append(
                {
                    "evaluations": b,
                    "best": best,
                    "median": float(np.median(fit)),
                    "max": float(fit.max()),
                    "falls": int(sum(e["info"].get("falls", 0) > 0 for e in log.entries[a:b])),
                }
            )
        best_genes = np.asarray(result.best_x)
        # generalisation: the best genotype unchanged on every ground
        sweep_grounds = [Ground(mu) for mu in p.eval_frictions]
        sweep_grounds += [Ground(p.eval_friction_waves, w) for w in p.eval_waves]
        start = time.perf_counter()
        with make_executor(p.executor, GroundEvaluator(runner)) as executor:
            sweep = executor.map([(best_genes, g) for g in sweep_grounds])
        sweep_wall = time.perf_counter() - start
        episodes = (result.evaluations - result.replayed) * len(grounds)
        metrics = {
            "robot": robot.name,
            "closed_loop": controller_params.sensors,
            "optimizer": p.optimizer.name,
            "evaluations": result.evaluations,
            "replayed": result.replayed,
            "genes": layout.size,
            "best_fitness": -float(result.best_cost),
            "train_frictions": p.train_frictions,
            "evolve_wall_s": evolve_wall,
            "episodes_per_s": episodes / evolve_wall if evolve_wall > 0 else 0.0,
            "sweep_wall_s": sweep_wall,
            "sweep_mean_distance_m": float(np.mean([s["distance"] for s in sweep if not s["waves"]])),
            "sweep_falls": int(sum(s["fell"] for s in sweep if not s["waves"])),
            "waves_falls": int(sum(s["fell"] for s in sweep if s["waves"])),
            "success": bool(np.isfinite(result.best_cost)),
        }
        self._write(out, manifest, controller_params, best_genes, metrics, generations, sweep)
        return metrics

    def _write(
        self,
        out: Path,
        manifest,
        controller_params: CTRNNGaitParams,
        genes: np.ndarray,
        metrics: dict,
        generations: list[dict],
        sweep: list[dict],
    ) -> None:
        from gaitstack_evo.evolve_plots import plot_fitness, plot_sweep

        params = controller_params.model_dump()
        params["genotype"] = [float(g) for g in genes]
        (out / "best.json").write_text(
            json.dumps({"fitness": metrics["best_fitness"], "controller": params}, indent=1) + "\n"
        )
        robot_name = manifest.robot.spec.name
        text = [
            f'name = "{manifest.name}-best"',
            f'description = "Replay of the best gait evolved by {manifest.name}"',
            f'[robot]\nname = "{robot_name}"',
            f'[world]\nterrain = [{{ name = "flat", params = {{ friction = {self.p.train_frictions[0]} }} }}]',
            '[controller]\nname = "ctrnn-oscillator"',
            "[controller.params]",
        ]
        for key, value in params.items():
            if value is None:
                continue
            text.append(f"{key} = {json.dumps(value)}")
        text += [
            '[task]\nname = "walk-forward"',
            f"params = {{ duration = {self.p.episode.duration} }}",
            f"[run]\nphysics_dt = {self.p.episode.physics_dt}\ncontrol_dt = {self.p.episode.control_dt}",
        ]
        (out / "best.toml").write_text("\n".join(text) + "\n")
        with (out / "history.csv").open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=["evaluations", "best", "median", "max", "falls"])
            writer.writeheader()
            writer.writerows(generations)
        (out / "sweep.json").write_text(json.dumps(sweep, indent=1) + "\n")
        lines = ["| ground | distance [m] | lateral [m] | straightness | fell |", "|---|---|---|---|---|"]
        lines += [
            f"| {s['ground']} | {s['distance']:.3f} | {s['lateral']:.3f} | {s['straightness']:.2f} | "
            f"{'yes' if s['fell'] else 'no'} |"
            for s in sweep
        ]
        (out / "sweep.md").write_text("\n".join(lines) + "\n")
        plot_fitness(generations, out / "fitness.png", title=f"{manifest.name}: fitness per generation")
        plot_sweep(
            sweep, out / "sweep.png", train=self.p.train_frictions, title=f"{manifest.name}: best gait unchanged"
        )
