"""Automated gait adaptation of rhex's clock gait: Nelder-Mead, CMA-ES and random search at equal
trial budgets, for each cost (specific resistance 'sr', speed-weighted 'v'), over seeds.

    uv run python tools/evo/tune_rhex.py --budget 300 --seeds 3          # the issue's full table
    uv run python tools/evo/tune_rhex.py --budget 60 --seeds 1           # a quick look

Each trial is the automated 8 m corridor experiment of ``gaitstack_evo.rhex_trials`` (run-up,
steering, abort and redo). Prints a Markdown table: hand-tuned and tuned speed and specific
resistance per optimiser and cost.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np
from gaitstack.robot import RobotDescription
from gaitstack_evo.bounds import Bounds
from gaitstack_evo.clock_gait import ClockGaitParams
from gaitstack_evo.optimize_loop import optimize
from gaitstack_evo.optimizers import (
    CMAES,
    CMAESParams,
    NelderMead,
    NelderMeadParams,
    RandomSearch,
    RandomSearchParams,
)
from gaitstack_evo.rhex_trials import RhexTrialRunner, TrialParams
from gaitstack_robots import robot_folder

HAND_TUNED = np.array([0.8, 0.5, 0.8, 0.0, 20.0, 0.5, 1.0, 0.0])  # period, duty, sweep, offset, kp, kd, smoothing, trim
LOWER = np.array([0.3, 0.2, 0.3, -0.5, 5.0, 0.1, 0.2, -0.2])
UPPER = np.array([1.2, 0.8, 2.0, 0.5, 60.0, 2.0, 1.0, 0.2])


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--budget", type=int, default=300, help="trials per tuning run")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--length", type=float, default=8.0, help="experiment length [m]")
    parser.add_argument(
        "--repeats",
        type=int,
        default=1,
        help="trials per candidate (mean cost; a failed one costs failed_cost): noise-aware tuning",
    )
    parser.add_argument("--only", default="", help="comma-separated optimiser:cost pairs, e.g. nelder-mead:v")
    args = parser.parse_args()
    runner = RhexTrialRunner(
        RobotDescription.from_folder(robot_folder("rhex")), TrialParams(corridor_length=args.length)
    )
    bounds = Bounds.of(LOWER, UPPER)
    hand = runner.run(ClockGaitParams.from_genotype(HAND_TUNED))
    print(
        f"machine: {platform.machine()}, Python {platform.python_version()}; budget {args.budget} trials, "
        f"{args.seeds} seed(s), {args.length} m experiments"
    )
    print(f"hand-tuned: speed {hand.speed:.3f} m/s, specific resistance {hand.specific_resistance:.3f}\n")
    print(
        "| optimiser | cost | seed | tuned speed [m/s] | speed / hand-tuned | tuned specific resistance | "
        "SR / hand-tuned | re-runs completed | failed trials | wall time [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    only = {tuple(x.split(":")) for x in args.only.split(",") if x}
    for cost_kind in ("sr", "v"):
        for name in ("nelder-mead", "cma-es", "random-search"):
            if only and (name, cost_kind) not in only:
                continue
            for seed in range(args.first_seed, args.first_seed + args.seeds):
                rng = np.random.default_rng(seed)
                if name == "nelder-mead":
                    opt = NelderMead(NelderMeadParams(x0=HAND_TUNED.tolist(), initial_step=0.15), bounds, rng)
                elif name == "cma-es":
                    opt = CMAES(CMAESParams(x0=HAND_TUNED.tolist(), sigma0=0.2), bounds, rng)
                else:
                    opt = RandomSearch(RandomSearchParams(popsize=10), bounds, rng)
                failed = [0]
                trial_rng = np.random.default_rng(1000 + seed)

                def cost(genes, _kind=cost_kind, trial_rng=trial_rng, failed=failed):
                    values = []
                    for _ in range(args.repeats):
                        result = runner.run(ClockGaitParams.from_genotype(genes), trial_rng)
                        failed[0] += result.status != "done"
                        values.append(result.cost(_kind, runner.p.failed_cost))
                    return float(np.mean(values))

                start = time.perf_counter()
                best = optimize(opt, cost, max(args.budget // args.repeats, 1))
                wall = time.perf_counter() - start
                finals = [
                    runner.run(ClockGaitParams.from_genotype(best.best_x), np.random.default_rng(99 + k))
                    for k in range(3)
                ]
                done = [f for f in finals if f.status == "done"]
                final = done[0] if done else finals[0]
                print(
                    f"| {name} | {cost_kind} | {seed} | {final.speed:.3f} | {final.speed / hand.speed:.2f}x | "
                    f"{final.specific_resistance:.3f} | {final.specific_resistance / hand.specific_resistance:.2f}x | "
                    f"{len(done)}/3 | {failed[0]} | {wall:.0f} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
