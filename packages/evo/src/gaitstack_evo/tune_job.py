"""``tune-gait``: automated gait adaptation of the ``rhex-clock`` gait by corridor trials.

The manifest's controller params are the hand-tuned starting gait (the 8 genes of
:mod:`gaitstack_evo.clock_gait`); the optimiser (Nelder-Mead by default, started from that gait
with an initial simplex of ``initial_step`` times each gene's range along every axis) minimises the
chosen cost of the automated trial (:mod:`gaitstack_evo.rhex_trials`): ``sr`` = specific
resistance P_av / (m g v_av), ``v`` = P_av / (m g v_av^3). A trial that fails every redo costs
``trial.failed_cost``. Trial randomness (the start heading of each attempt) is seeded from the
run seed and the trial index, so a resumed run continues as an unbroken one.

After the budget, the hand-tuned and the tuned gait are each re-run ``final_trials`` times.
Result folder: ``checkpoint.json``, ``best.json``, ``history.csv`` (every trial), ``summary.md``
(pre- vs post-tune speed, specific resistance and f_v, like the original paper's table) and
``tuning.png``.
"""

from __future__ import annotations

import csv
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from gaitstack import GaitstackError, Job, JobContext, Params, RobotDescription
from pydantic import Field

from gaitstack_evo.bounds import Bounds
from gaitstack_evo.clock_gait import GENES, ClockGaitParams
from gaitstack_evo.evaluation_log import EvaluationLog
from gaitstack_evo.executors import ExecutorParams, make_executor
from gaitstack_evo.job_common import JobProgress, OptimizerRef, build_optimizer, fingerprint
from gaitstack_evo.optimize_loop import optimize_logged
from gaitstack_evo.rhex_trials import RhexTrialRunner, TrialParams

LOWER = [0.3, 0.2, 0.3, -0.5, 5.0, 0.1, 0.2, -0.2]  # period, duty, sweep, offset, kp, kd, smoothing, trim
UPPER = [1.2, 0.8, 2.0, 0.5, 60.0, 2.0, 1.0, 0.2]


class TuneGaitParams(Params):
    optimizer: OptimizerRef = Field(
        default_factory=lambda: OptimizerRef(name="nelder-mead", params={"initial_step": 0.15}),
        description="registered optimiser; x0 defaults to the manifest's gait",
    )
    budget: int = Field(300, ge=1, description="trials of the full run (candidates = budget // repeats)")
    cost: Literal["sr", "v"] = Field("v", description="sr: P/(m g v); v: P/(m g v^3)")
    repeats: int = Field(1, ge=1, description="trials averaged per candidate (noise-aware tuning)")
    trial: TrialParams = Field(default_factory=TrialParams, description="the corridor trial")
    lower: list[float] = Field(LOWER, description=f"lower gene bounds ({', '.join(GENES)})")
    upper: list[float] = Field(UPPER, description="upper gene bounds")
    final_trials: int = Field(3, ge=1, description="re-runs of the hand-tuned and the tuned gait")
    executor: ExecutorParams = Field(
        default_factory=lambda: ExecutorParams(kind="local"), description="where trials run"
    )


def genes_of(params: ClockGaitParams) -> np.ndarray:
    return np.array([getattr(params, g) for g in GENES], dtype=float)


@dataclass
class TrialEvaluator:
    """Item (index, genes) -> (cost, info): ``repeats`` trials, seeded by (seed, index); picklable."""

    robot_folder: str
    trial: TrialParams
    cost_kind: str
    repeats: int
    seed: int
    extra: dict[str, Any]
    _runner: RhexTrialRunner | None = None

    def __getstate__(self) -> dict:
        return {**self.__dict__, "_runner": None}

    def runner(self) -> RhexTrialRunner:
        if self._runner is None:
            self._runner = RhexTrialRunner(RobotDescription.from_folder(self.robot_folder), self.trial)
        return self._runner

    def __call__(self, item: tuple[int, np.ndarray]) -> tuple[float, dict[str, Any]]:
        index, genes = item
        rng = np.random.default_rng([self.seed, index])
        results = [
            self.runner().run(ClockGaitParams.from_genotype(genes, **self.extra), rng) for _ in range(self.repeats)
        ]
        costs = [r.cost(self.cost_kind, self.trial.failed_cost) for r in results]
        done = [r for r in results if r.status == "done"]
        return float(np.mean(costs)), {
            "speed": float(np.mean([r.speed for r in done])) if done else 0.0,
            "specific_resistance": float(np.mean([r.specific_resistance for r in done])) if done else None,
            "failed": len(results) - len(done),
            "attempts": int(sum(r.attempts for r in results)),
        }


class TuneGait(Job):
    def __init__(self, params: TuneGaitParams) -> None:
        self.p = params

    def run_job(self, context: JobContext) -> dict[str, Any]:
        p, manifest, out = self.p, context.manifest, context.out_dir
        gait = manifest.controller.params
        if not isinstance(gait, ClockGaitParams):
            raise GaitstackError(
                f"tune-gait tunes the rhex-clock gait, the manifest names '{manifest.controller.spec.name}'",
                where="controller.name",
                choices=["rhex-clock"],
            )
        bounds = Bounds.of(p.lower, p.upper, where="task.params.lower/upper")
        hand = genes_of(gait)
        bounds.check(hand, "controller.params (the hand-tuned gait)")
        seed, budget = manifest.model.seed, context.budget or p.budget
        optimizer = build_optimizer(p.optimizer, bounds, seed, defaults={"x0": hand.tolist()})
        extra = {k: v for k, v in gait.model_dump().items() if k not in GENES}
        evaluator = TrialEvaluator(str(manifest.robot.spec.folder), p.trial, p.cost, p.repeats, seed, extra)
        log = EvaluationLog.load_or_new(out / "checkpoint.json", fingerprint(manifest, budget), context.resume)
        bar = JobProgress(f"tune {manifest.name}", max(budget // p.repeats, 1), context.progress)

        def on_round(done: int, partial, new: list[dict]) -> None:
            bar.update(done, f"best cost {partial.best_cost:.3f}")

        start = time.perf_counter()
        with make_executor(p.executor, evaluator) as executor:
            result = optimize_logged(
                optimizer, executor.map, max(budget // p.repeats, 1), log, out / "checkpoint.json", on_round
            )
            wall = time.perf_counter() - start
            k = p.final_trials
            bar.update(max(budget // p.repeats, 1), f"then {2 * k} final trials (hand-tuned and best gait, {k} each)")
            finals = executor.map(
                [(10**6 + i, hand) for i in range(k)] + [(10**6 + i, np.asarray(result.best_x)) for i in range(k)]
            )
        bar.close()
        runner = evaluator.runner()

        def summary(rows: list) -> dict[str, float]:
            speeds = [r[1]["speed"] for r in rows if r[1]["failed"] == 0]
            srs = [r[1]["specific_resistance"] for r in rows if r[1]["failed"] == 0]
            v = float(np.mean(speeds)) if speeds else 0.0
            sr = float(np.mean(srs)) if srs else float("inf")
            return {
                "speed": v,
                "specific_resistance": sr,
                "f_v": sr / v**2 if v > 0 else float("inf"),
                "completed": len(speeds),
                "runs": len(rows),
            }

        pre, post = summary(finals[:k]), summary(finals[k:])
        metrics = {
            "optimizer": p.optimizer.name,
            "cost": p.cost,
            "trials": result.evaluations * p.repeats,
            "replayed": result.replayed,
            "best_cost": float(result.best_cost),
            "wall_s": wall,
            "mass_kg": runner.mass,
            "pre": pre,
            "post": post,
            "speed_ratio": post["speed"] / pre["speed"] if pre["speed"] > 0 else float("inf"),
            "sr_ratio": post["specific_resistance"] / pre["specific_resistance"],
            "success": post["completed"] > 0,
        }
        self._write(out, manifest, gait, np.asarray(result.best_x), log, metrics)
        return metrics

    def _write(
        self, out: Path, manifest, gait: ClockGaitParams, best: np.ndarray, log: EvaluationLog, metrics: dict
    ) -> None:
        from gaitstack_evo.tune_plots import plot_tuning

        tuned = {**gait.model_dump(), **dict(zip(GENES, map(float, best)))}
        (out / "best.json").write_text(
            json.dumps({"cost": metrics["best_cost"], "controller": tuned, "hand_tuned": gait.model_dump()}, indent=1)
            + "\n"
        )
        with (out / "history.csv").open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["trial", "cost", "speed", "specific_resistance", "failed", *GENES])
            for i, e in enumerate(log.entries):
                info = e["info"]
                writer.writerow(
                    [i, e["cost"], info.get("speed"), info.get("specific_resistance"), info.get("failed"), *e["x"]]
                )
        pre, post = metrics["pre"], metrics["post"]
        lines = [
            f"# {manifest.name}: {metrics['optimizer']} on cost '{metrics['cost']}', {metrics['trials']} trials",
            "",
            "| gait | speed [m/s] | specific resistance | f_v [s^2/m^2] | re-runs completed |",
            "|---|---|---|---|---|",
            f"| hand-tuned | {pre['speed']:.3f} | {pre['specific_resistance']:.3f} | {pre['f_v']:.3f} | "
            f"{pre['completed']}/{pre['runs']} |",
            f"| tuned | {post['speed']:.3f} | {post['specific_resistance']:.3f} | {post['f_v']:.3f} | "
            f"{post['completed']}/{post['runs']} |",
            "",
            f"speed x{metrics['speed_ratio']:.2f}, specific resistance x{metrics['sr_ratio']:.2f}",
        ]
        (out / "summary.md").write_text("\n".join(lines) + "\n")
        plot_tuning(
            log.entries,
            out / "tuning.png",
            failed_cost=self.p.trial.failed_cost,
            title=f"{manifest.name}: {metrics['optimizer']}, cost {metrics['cost']}",
        )
