"""Issue 22's tables for an aliengo primitive: `gaitstack eval` over commands across the plane on flat ground and
over the issue's terrains, 20 held-out episodes per case (the initial heading jittered per episode).

    uv run python tools/primitives/quadruped_terrain_eval.py [--primitive NAME_OR_FOLDER] [--episodes 20]
        [--manifest integration/manifests/primitive-aliengo-trot.toml] [--results results/primitives/eval-<name>-terrain]
        [--cases vx+1.0 rough3 ...]

Cases (10 s, the first second standing):
- flat commands: vx 0.5 / 1.0 / 1.5 / -1.0 m/s, vy +-0.6 m/s, yaw rate +-1.0 rad/s, one mixed command. The heading
  drift is the heading change of the cases with a zero yaw-rate command.
- rough3: smoothed noise of std 1.5 cm (+-2 std = +-3 cm) from x = 0 to 12 m, at 1.0 m/s.
- rough-std2: the noise of std 2 cm the issue found the flat trot falling on (5/5).
- slope15: 15 deg up (2 m, 0.54 m rise), a 1.5 m top, 15 deg down, at 1.0 m/s; crossed past x = 7.5 m.
- stairs8: 6 steps of 8 cm up (0.3 m treads), a 1.5 m landing, 6 steps down, at 1.0 m/s; crossed past x = 7.0 m.
- push20Ns: 20 N s sideways over 0.1 s at 5 s (about 0.9 m/s of aliengo's base velocity), at 1.0 m/s.
- friction0.3: the ground at friction 0.3, at 1.0 m/s.
Each case's eval.json goes to <results>/<case>/ (the run folders of the first episodes to runs/).
"""

from __future__ import annotations

import argparse
from pathlib import Path

WIDE = 3.0  # the courses' width [m]: wider than the flat trot's old lateral drift over their length


def _command(vx: float, vy: float = 0.0, yaw_rate: float = 0.0) -> tuple[dict, None]:
    return {"task.params.command": [vx, vy, yaw_rate]}, None


def _ground(*features: dict) -> dict:
    """The flat ground with these terrain features on it."""
    return {"world.terrain": [{"name": "flat"}, *features]}


def _rough(std: float) -> tuple[dict, None]:
    """Smoothed noise of standard deviation ``std`` [m] from x = 1 to 13 m."""
    patch = {"mode": "rough", "center": [7.0, 0.0], "size": [12.0, 6.0], "amplitude": std}
    return _ground({"name": "heightfield", "params": patch}), None


def _up_and_down(name: str, up: dict, down: dict, cross_x: float) -> tuple[dict, float]:
    """A ``name`` feature up, then the same down (``direction = "down"``), both ``WIDE`` wide."""
    return _ground(
        {"name": name, "params": {**up, "width": WIDE}},
        {"name": name, "params": {**down, "width": WIDE, "direction": "down"}},
    ), cross_x


STEPS = {"step_height": 0.08, "step_depth": 0.3, "count": 6}
CASES: dict[str, tuple[dict, float | None]] = {  # overrides, the x a crossing must pass [m] (None: no course)
    "vx+0.5": _command(0.5),
    "vx+1.0": _command(1.0),
    "vx+1.5": _command(1.5),
    "vx-1.0": _command(-1.0),
    "vy+0.6": _command(0.0, 0.6),
    "vy-0.6": _command(0.0, -0.6),
    "yaw+1.0": _command(0.0, 0.0, 1.0),
    "yaw-1.0": _command(0.0, 0.0, -1.0),
    "mixed": _command(0.8, 0.3, -0.5),
    "rough3": _rough(0.015),
    "rough-std2": _rough(0.02),
    "slope15": _up_and_down(
        "slope",
        {"angle": 15.0, "start_x": 1.5, "length": 2.0, "plateau": 1.5},
        {"angle": 15.0, "start_x": 5.0, "length": 2.0, "plateau": 0.0},
        7.5,
    ),
    "stairs8": _up_and_down(
        "stairs", {**STEPS, "start_x": 1.5, "landing": 1.5}, {**STEPS, "start_x": 4.8, "landing": 0.0}, 7.0
    ),
    "push20Ns": ({"task.params.pushes": [{"time": 5.0, "impulse": [0.0, 20.0, 0.0], "duration": 0.1}]}, None),
    "friction0.3": ({"world.terrain": [{"name": "flat", "params": {"friction": 0.3}}]}, None),
}
FORWARD = {"task.params.command": [1.0, 0.0, 0.0]}  # the terrain cases' command unless they set one


def main() -> None:
    from gaitstack_primitives.primitive_eval import evaluate_cases

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--manifest", default="integration/manifests/primitive-aliengo-trot.toml")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--primitive", default=None, help="evaluate this library entry or folder instead")
    parser.add_argument("--results", default=None, help="default results/primitives/eval-<primitive>-terrain")
    parser.add_argument("--cases", nargs="*", default=None, help=f"default: all of {list(CASES)}")
    args = parser.parse_args()
    unknown = [c for c in args.cases or [] if c not in CASES]
    if unknown:
        raise SystemExit(f"unknown cases {unknown}; the cases: {list(CASES)}")
    name = Path(args.primitive).name if args.primitive else Path(args.manifest).stem.removeprefix("primitive-")
    results = Path(args.results or f"results/primitives/eval-{name}-terrain")
    chosen = {}
    for case in args.cases or list(CASES):
        overrides, cross_x = CASES[case]
        overrides = {**FORWARD, **overrides}
        if args.primitive:
            overrides["controller.params.name"] = args.primitive
        chosen[case] = (overrides, cross_x)
    rows = evaluate_cases(Path(args.manifest), chosen, args.episodes, results, f"eval-{name}")
    print(f"\n{args.episodes} episodes per case ({args.manifest}, primitive {args.primitive or 'of the manifest'})")
    print(
        "| case | command (vx, vy, yaw rate) | falls | crossed | mean abs error vx / vy [m/s] | yaw rate per tick / 1 s [rad/s] | "
        "mean vx [m/s] | mean abs heading change (wrapped) / mean turned [rad] | windows following the automaton |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for case, s in rows:
        command = {**FORWARD, **CASES[case][0]}["task.params.command"]
        crossed = f"{s['crossed']}/{s['episodes']}" if "crossed" in s else "-"
        follow = f"{s['follow_share']:.2f} (min {s['min_follow_share']:.2f})" if "follow_share" in s else "-"
        print(
            f"| {case} | {tuple(command)} | {s['falls']}/{s['episodes']} | {crossed} | "
            f"{s['mean_vx_error']:.3f} / {s['mean_vy_error']:.3f} | {s['mean_yaw_rate_error']:.3f} / {s['mean_yaw_rate_error_1s']:.3f} | "
            f"{s['mean_vx']:.2f} | {s['mean_abs_heading_change_rad']:.2f} / {s['mean_heading_turned_rad']:+.2f} | {follow} |"
        )


if __name__ == "__main__":
    main()
