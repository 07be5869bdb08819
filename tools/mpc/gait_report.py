"""Run every integration/manifests/mpc-*.toml and print the issue's figures as a Markdown table.

    uv run python tools/mpc/gait_report.py [--out-root runs/mpc-report]

Per run: fell, mean and max absolute velocity error of each commanded component (vx, vy, yaw rate),
lateral drift (largest sideways excursion from the start heading), and the fraction of time the
sensed foot contacts agree with the gait's planned schedule. Run folders (with plots) go to
``--out-root``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from gaitstack import api

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--out-root", default="runs/mpc-report")
    args = parser.parse_args()
    print(
        "| manifest | command (vx, vy, yaw rate) | fell | vx mean / max [m/s] | vy mean / max [m/s] | "
        "yaw rate mean / max [rad/s] | lateral drift [m] | contact agreement | real-time factor |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for path in sorted((ROOT / "integration/manifests").glob("mpc-*.toml")):
        manifest = api.load_manifest(path)
        result = api.build(manifest).run(Path(args.out_root) / path.stem)
        m = result.metrics
        mean, mx = m["mean_abs_error"], m["max_abs_error"]
        cmd = manifest.task.params.command
        print(
            f"| {path.name} | {tuple(cmd)} | {m['fell']} | {mean['vx']:.3f} / {mx['vx']:.3f} | "
            f"{mean['vy']:.3f} / {mx['vy']:.3f} | {mean['yaw_rate']:.3f} / {mx['yaw_rate']:.3f} | "
            f"{m['lateral_drift_m']:.3f} | {m['controller']['contact_agreement']:.3f} | {m['realtime_factor']:.2f} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
