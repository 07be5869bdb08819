"""Issue 14's walk table: `gaitstack eval` of the walk primitive over the command range, turning, a lateral push
and friction 0.5, 20 held-out episodes each (10 s, the initial heading jittered per episode).

    uv run python tools/primitives/humanoid_walk_eval.py [--manifest integration/manifests/primitive-humanoid22-walk.toml]
        [--episodes 20] [--primitive NAME_OR_FOLDER] [--results results/primitives/eval-humanoid22-walk]

Each case's eval.json goes to <results>/<case>/ (the run folders of the first episodes to runs/); the table
prints falls, the vx and yaw-rate errors per tick and over 1 s windows (speed and pelvis yaw swing within every
step: the per-tick figures measure that ripple, the 1 s ones the walk's mean), mean vx, the joint RMS error to the
reference and the heading change.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

CASES: dict[str, dict] = {
    "vx0.50": {"task.params.command": [0.5, 0.0, 0.0]},
    "vx0.75": {"task.params.command": [0.75, 0.0, 0.0]},
    "vx1.00": {"task.params.command": [1.0, 0.0, 0.0]},
    "vx0.75-yaw+0.3": {"task.params.command": [0.75, 0.0, 0.3]},
    "vx0.75-yaw-0.3": {"task.params.command": [0.75, 0.0, -0.3]},
    # 15 N s sideways over 0.1 s at 5 s: 0.27 m/s of the 55.7 kg robot's base velocity
    "push-15Ns": {
        "task.params.command": [0.75, 0.0, 0.0],
        "task.params.pushes": [{"time": 5.0, "impulse": [0.0, 15.0, 0.0], "duration": 0.1}],
    },
    "friction0.5": {
        "task.params.command": [0.75, 0.0, 0.0],
        "world.terrain": [{"name": "flat", "params": {"friction": 0.5}}],
    },
}


def main() -> None:
    from gaitstack_primitives.primitive_eval import evaluate_manifest

    parser = argparse.ArgumentParser()
    parser.add_argument("--manifest", default="integration/manifests/primitive-humanoid22-walk.toml")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--primitive", default=None, help="evaluate this library entry or folder instead")
    parser.add_argument("--results", default="results/primitives/eval-humanoid22-walk")
    parser.add_argument("--cases", nargs="*", default=list(CASES))
    args = parser.parse_args()
    results = Path(args.results)
    rows = []
    for case in args.cases:
        overrides = dict(CASES[case])
        if args.primitive:
            overrides["controller.params.name"] = args.primitive
        out = Path("runs") / f"eval-humanoid22-walk-{case}"
        summary = evaluate_manifest(Path(args.manifest), args.episodes, out, overrides=overrides)
        (results / case).mkdir(parents=True, exist_ok=True)
        shutil.copyfile(out / "eval.json", results / case / "eval.json")
        rows.append((case, summary))
        print(case, json.dumps({k: v for k, v in summary.items() if isinstance(v, (int, float))}), flush=True)
    print(f"\n{args.episodes} episodes per case, 10 s each")
    print(
        "| case | falls | vx error per tick / 1 s [m/s] | mean vx [m/s] | yaw-rate error per tick / 1 s [rad/s] | "
        "joint RMS to reference [rad] | mean abs heading change [rad] |"
    )
    print("|---|---|---|---|---|---|---|")
    for case, s in rows:
        print(
            f"| {case} | {s['falls']}/{s['episodes']} | {s['mean_vx_error']:.3f} / {s['mean_vx_error_1s']:.3f} | "
            f"{s['mean_vx']:.2f} | "
            f"{s['mean_yaw_rate_error']:.2f} / {s['mean_yaw_rate_error_1s']:.3f} | "
            f"{s.get('mean_joint_rms_to_reference_rad', float('nan')):.3f} | {s['mean_abs_heading_change_rad']:.2f} |"
        )


if __name__ == "__main__":
    main()
