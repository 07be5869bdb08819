"""The rhex tuning comparison through `gaitstack tune` itself: Nelder-Mead, CMA-ES and random search,
each for several seeds, on one tuning manifest (its budget, cost, noise-aware repeats and corridor
trial), then one Markdown table of the runs' metrics.json.

    uv run python tools/evo/tune_table.py [--manifest integration/manifests/tune-rhex-nelder-mead.toml]
        [--seeds 0 1 2] [--budget 300] [--out runs/tune-table]

Each run is an ordinary tune job in <out>/<optimizer>-seed<k> (resumable: a run folder that has its
metrics.json is read, not re-run). The optimisers start from the manifest's hand-tuned gait
(Nelder-Mead with its initial step, CMA-ES with sigma0 0.2 of the gene ranges); random search samples
the bounds. Columns: speed and specific resistance of the tuned gait over its final re-runs, against
the hand-tuned gait's.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from gaitstack import api

OPTIMIZERS = {
    "nelder-mead": {"name": "nelder-mead", "params": {"initial_step": 0.15, "reevaluate_every": 0}},
    "cma-es": {"name": "cma-es", "params": {"sigma0": 0.2}},
    "random-search": {"name": "random-search", "params": {"popsize": 10}},
}


def fmt(value, spec: str, unit: str = "") -> str:
    """A figure for the table; a dash for none (a gait that completed no re-run has no SR)."""
    return "—" if value is None else f"{value:{spec}}{unit}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--manifest", default="integration/manifests/tune-rhex-nelder-mead.toml")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--budget", type=int, default=None, help="trials per run (default: the manifest's)")
    parser.add_argument("--optimizers", nargs="+", default=list(OPTIMIZERS), choices=list(OPTIMIZERS))
    parser.add_argument("--out", default="runs/tune-table")
    args = parser.parse_args()
    rows = []
    for name in args.optimizers:
        for seed in args.seeds:
            out = Path(args.out) / f"{name}-seed{seed}"
            done = out / "metrics.json"
            if not done.is_file():
                overrides = {"seed": seed, "task.params.optimizer": OPTIMIZERS[name], "name": f"tune-rhex-{name}"}
                if args.budget is not None:
                    overrides["task.params.budget"] = args.budget
                print(f"{name}, seed {seed} -> {out}", flush=True)
                api.run_job(api.load_manifest(args.manifest, overrides), out=out)
            rows.append((name, seed, json.loads(done.read_text())))
    print(
        "\n| optimiser | seed | trials | tuned speed [m/s] | speed / hand-tuned | tuned specific resistance "
        "| SR / hand-tuned | re-runs completed | wall time [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for name, seed, m in rows:
        post = m["post"]
        print(
            f"| {name} | {seed} | {m['trials']} | {fmt(post['speed'], '.3f')} | {fmt(m['speed_ratio'], '.2f', 'x')} | "
            f"{fmt(post['specific_resistance'], '.3f')} | {fmt(m['sr_ratio'], '.2f', 'x')} | "
            f"{post['completed']}/{post['runs']} | {m['wall_s']:.0f} |"
        )
    hand = rows[0][2]["pre"] if rows else None
    if hand:
        print(f"\nhand-tuned: speed {hand['speed']:.3f} m/s, specific resistance {hand['specific_resistance']:.3f}")


if __name__ == "__main__":
    main()
