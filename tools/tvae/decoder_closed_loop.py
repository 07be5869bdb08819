"""Falls of a trained TVAE driving a1 in closed loop (controller ``tvae-decoder``), over episodes that start
at different points of the gait clock.

    uv run python tools/tvae/decoder_closed_loop.py [--model runs/tvae-train-a1] [--episodes 20] [--duration 10]

Each episode runs integration/manifests/tvae-decoder-a1-trot.toml with ``controller.params.phase0`` =
k / episodes; a fall is the run loop's (robot.toml's thresholds).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    import gaitstack

    parser = argparse.ArgumentParser()
    parser.add_argument(
        "--model", default="", help="a `gaitstack tvae train` result folder (default: the packaged one)"
    )
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--gait", default="trot")
    args = parser.parse_args()
    manifest_path = ROOT / "integration/manifests/tvae-decoder-a1-trot.toml"
    rows = []
    for k in range(args.episodes):
        overrides = {
            "controller.params.phase0": k / args.episodes,
            "controller.params.gait": args.gait,
            "task.params.duration": args.duration,
            "run.video": False,
        }
        if args.model:
            overrides["controller.params.model"] = args.model
        result = gaitstack.build(gaitstack.load_manifest(manifest_path, overrides=overrides)).run(write=False)
        m = result.metrics
        rows.append((bool(m["fell"]), float(m["duration_s"]), float(m["distance_m"])))
    fell = [r for r in rows if r[0]]
    print(
        f"{args.gait} decoder, {args.episodes} episodes of {args.duration} s: {len(fell)} falls ({len(fell) / len(rows):.0%})"
    )
    print(
        f"distance median {np.median([r[2] for r in rows]):.2f} m, mean speed {np.mean([r[2] / r[1] for r in rows]):.3f} m/s"
    )
    if fell:
        print("fall times [s]:", sorted(round(r[1], 2) for r in fell))


if __name__ == "__main__":
    main()
