"""Issue 14's tables for the humanoid22 primitives: `gaitstack eval` of one primitive over its cases, 20 held-out
episodes each (the initial heading jittered per episode).

    uv run python tools/primitives/humanoid_walk_eval.py [--gait walk|run|crouch|slope] [--episodes 20]
        [--primitive NAME_OR_FOLDER] [--manifest M] [--results results/primitives/eval-humanoid22-<gait>]

walk: flat ground over the command range, turning, a lateral push and friction 0.5 (10 s). run: flat ground at 2.0,
2.25 and 2.5 m/s (its command range), a push and friction 0.5 at 2.25 m/s (10 s); the flight share (ticks with both feet off the ground)
is the table's last column. crouch: the fire scene's
passage (3 m long, 0.8 m wide, 1.6 m high) at 0.3 and 0.5 m/s, with a push before it and on friction 0.5 (14 s):
crossed, and the episodes that touched the ceiling bar or a wall. slope: the fire scene's 15 deg ramp up and down
(4.4 m) at 0.5 and 0.75 m/s and on friction 0.5 (16 s): crossed. Each case's eval.json goes to <results>/<case>/ (the
run folders of the first episodes to runs/); the table prints falls, crossings and touches where the gait has a
course, the vx and yaw-rate errors per tick and over 1 s windows (speed and pelvis yaw swing within every step: the
per-tick figures measure that ripple, the 1 s ones the walk's mean), mean vx, the joint RMS error to the reference and
the heading change.
"""

from __future__ import annotations

import argparse
import tomllib
from pathlib import Path

# "friction": every terrain feature of the gait's manifest (ground and course alike) at that friction


def _forward(vx: float, **more) -> dict:
    return {"task.params.command": [vx, 0.0, 0.0], **more}


def _robustness(vx: float, push_time: float) -> dict[str, dict]:
    """A 15 N s sideways push over 0.1 s at ``push_time`` [s] (0.27 m/s of the 55.7 kg robot's base velocity), and
    friction 0.5, both at ``vx``."""
    push = [{"time": push_time, "impulse": [0.0, 15.0, 0.0], "duration": 0.1}]
    return {"push-15Ns": _forward(vx, **{"task.params.pushes": push}), "friction0.5": _forward(vx, friction=0.5)}


WALK_CASES: dict[str, dict] = {
    "vx0.50": _forward(0.5),
    "vx0.75": _forward(0.75),
    "vx1.00": _forward(1.0),
    "vx0.75-yaw+0.3": {"task.params.command": [0.75, 0.0, 0.3]},
    "vx0.75-yaw-0.3": {"task.params.command": [0.75, 0.0, -0.3]},
    **_robustness(0.75, 5.0),
}
CROUCH_CASES: dict[str, dict] = {
    "vx0.30": _forward(0.3, **{"task.params.duration": 22.0}),
    "vx0.50": _forward(0.5),
    **_robustness(0.5, 2.0),  # the push before the passage
}
SLOPE_CASES: dict[str, dict] = {
    "vx0.50": _forward(0.5),
    "vx0.75": _forward(0.75, **{"task.params.duration": 11.0}),
    "friction0.5": _forward(0.5, friction=0.5),
}
RUN_CASES: dict[str, dict] = {
    "vx2.0": _forward(2.0),
    "vx2.25": _forward(2.25),
    "vx2.5": _forward(2.5),
    **_robustness(2.25, 5.0),
}
GAITS = {  # cases, manifest, the x a crossing must pass [m] (None: no course)
    "walk": (WALK_CASES, "integration/manifests/primitive-humanoid22-walk.toml", None),
    "run": (RUN_CASES, "primitive-humanoid22-run.toml", None),
    "crouch": (CROUCH_CASES, "primitive-humanoid22-crouch.toml", 5.5),
    "slope": (SLOPE_CASES, "primitive-humanoid22-slope.toml", 6.4),
}


def _manifest(name: str) -> Path:
    """A gait's evaluation manifest: in integration/manifests once its primitive is in the library, in
    experiments/humanoid before."""
    for folder in (Path("."), Path("integration/manifests"), Path("experiments/humanoid")):
        if (folder / name).is_file():
            return folder / name
    raise SystemExit(f"no evaluation manifest {name} in integration/manifests or experiments/humanoid")


def _overrides(case: dict, manifest: Path) -> dict:
    """A case's manifest overrides; its "friction" becomes the manifest's terrain list at that friction."""
    out = {k: v for k, v in case.items() if k != "friction"}
    if "friction" in case:
        terrain = tomllib.loads(manifest.read_text()).get("world", {}).get("terrain", [{"name": "flat"}])
        out["world.terrain"] = [{**t, "params": {**t.get("params", {}), "friction": case["friction"]}} for t in terrain]
    return out


def main() -> None:
    from gaitstack_primitives.primitive_eval import evaluate_cases

    parser = argparse.ArgumentParser()
    parser.add_argument("--gait", default="walk", choices=list(GAITS))
    parser.add_argument("--manifest", default=None, help="the gait's evaluation manifest (default: its own)")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--primitive", default=None, help="evaluate this library entry or folder instead")
    parser.add_argument("--results", default=None, help="default results/primitives/eval-humanoid22-<gait>")
    parser.add_argument("--cases", nargs="*", default=None, help="default: all of the gait's")
    args = parser.parse_args()
    cases, manifest_name, cross_x = GAITS[args.gait]
    manifest = Path(args.manifest) if args.manifest else _manifest(manifest_name)
    results = Path(args.results or f"results/primitives/eval-humanoid22-{args.gait}")
    chosen = {}
    for case in args.cases or list(cases):
        overrides = _overrides(cases[case], manifest)
        if args.primitive:
            overrides["controller.params.name"] = args.primitive
        chosen[case] = (overrides, cross_x)
    rows = evaluate_cases(manifest, chosen, args.episodes, results, f"eval-humanoid22-{args.gait}")
    print(f"\n{args.episodes} episodes per case ({manifest})")
    course = "crossed | touched bar / walls | " if cross_x is not None else ""
    print(
        f"| case | falls | {course}vx error per tick / 1 s [m/s] | mean vx [m/s] | yaw-rate error per tick / 1 s "
        "[rad/s] | joint RMS to reference [rad] | mean abs heading change [rad] | flight share |"
    )
    print("|---|---|" + ("---|---|" if cross_x is not None else "") + "---|---|---|---|---|---|")
    for case, s in rows:
        crossed = ""
        if cross_x is not None:
            touched = {k: v for k, v in s["touched_episodes"].items() if k.split(":")[1] in ("overhead-bar", "box")}
            crossed = f"{s['crossed']}/{s['episodes']} | {', '.join(f'{v}' for v in touched.values()) or '-'} | "
        print(
            f"| {case} | {s['falls']}/{s['episodes']} | {crossed}{s['mean_vx_error']:.3f} / {s['mean_vx_error_1s']:.3f} | "
            f"{s['mean_vx']:.2f} | "
            f"{s['mean_yaw_rate_error']:.2f} / {s['mean_yaw_rate_error_1s']:.3f} | "
            f"{s.get('mean_joint_rms_to_reference_rad', float('nan')):.3f} | {s['mean_abs_heading_change_rad']:.2f} | "
            f"{s['mean_flight_share']:.2f} |"
        )


if __name__ == "__main__":
    main()
