"""The a1 terrain-switch scenario over seeded runs: falls, course crossed, false switches, terrains met
in the wrong gait, and how far before each terrain the switch came (the controller's judged switches).

    uv run python tools/scheduler/seed_table.py [--seeds 10] [--manifest integration/manifests/terrain-switch-a1.toml]

Each seed re-draws the camera noise; runs go to runs/seed-table/seed<N> (existing ones are read, not re-run).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def main() -> None:
    import gaitstack
    from gaitstack_scheduler.switching_rule import TERRAIN_GAITS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--manifest", default="integration/manifests/terrain-switch-a1.toml")
    parser.add_argument("--out", type=Path, default=Path("runs/seed-table"))
    args = parser.parse_args()
    rows = []
    for seed in range(args.seeds):
        folder = args.out / f"seed{seed}"
        if not (folder / "metrics.json").is_file():
            manifest = gaitstack.load_manifest(args.manifest, overrides={"seed": seed})
            gaitstack.build(manifest).run(folder)
        rows.append((seed, json.loads((folder / "metrics.json").read_text())))
    print(
        "| seed | fell | distance [m] | false switches | terrains met in the wrong gait | switch before each terrain [m] |"
    )
    print("|---|---|---|---|---|---|")
    for seed, m in rows:
        c = m["controller"]
        before = ", ".join(
            f"{t['class']} {t['before_m']:.2f}"
            if t["gait"] == TERRAIN_GAITS[t["class"]] and t["before_m"] is not None
            else f"{t['class']}: in {t['gait']}"
            for t in c.get("terrains", [])
        )
        print(
            f"| {seed} | {m['fell']} | {m['distance_m']:.1f} | {c.get('false_switches')} | {c.get('missed_terrains')} | {before} |"
        )
    falls = sum(m["fell"] for _, m in rows)
    false = sum(m["controller"].get("false_switches") or 0 for _, m in rows)
    missed = sum(m["controller"].get("missed_terrains") or 0 for _, m in rows)
    print(f"\n{len(rows)} runs: {falls} falls, {false} false switches, {missed} terrains met in the wrong gait")


if __name__ == "__main__":
    main()
