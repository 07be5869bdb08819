"""Robustness of the convex-MPC trot on a1: pushes, slopes, low friction, rough ground.

    uv run python tools/mpc/robustness.py            # prints a Markdown table

Every scenario trots at vx = 0.3 m/s (1 s standing first) and counts as survived when the robot has
not fallen by the end. Pushes are lateral (+y) impulses spread over 0.1 s at t = 4 s, swept upward;
the largest impulse survived is reported.
"""

from __future__ import annotations

import textwrap

from gaitstack import api


def run(terrain: str, duration: float = 12.0, pushes: str = "", controller_extra: str = "", robot_extra: str = ""):
    text = textwrap.dedent(f"""\
        name = "robustness"
        [robot]
        name = "a1"
        {robot_extra}
        [world]
        terrain = {terrain}
        [controller]
        name = "convex-mpc"
        params = {{ gait = "trot"{controller_extra} }}
        [task]
        name = "track-velocity"
        params = {{ duration = {duration}, stand_time = 1.0, command = [0.3, 0.0, 0.0]{pushes} }}
        """)
    return api.run(api.loads_manifest(text), write=False).metrics


def row(name: str, m: dict) -> str:
    ok = "survived" if not m["fell"] else f"**fell** ({m['fall_reason']})"
    return (
        f"| {name} | {ok} | {m['distance_m']:.2f} | {m['mean_abs_error']['vx']:.3f} | "
        f"{m['lateral_drift_m']:.3f} | {m['controller']['failures']} |"
    )


def main() -> None:
    flat = '[{ name = "flat" }]'
    print("| scenario | result | distance [m] | mean vx error [m/s] | lateral drift [m] | QP failures |")
    print("|---|---|---|---|---|---|")
    largest = None
    for impulse in (5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 50.0):
        m = run(
            flat, duration=8.0, pushes=f", pushes = [{{ time = 4.0, impulse = [0.0, {impulse}, 0.0], duration = 0.1 }}]"
        )
        print(row(f"lateral push {impulse:.0f} N s at t = 4 s", m), flush=True)
        if m["fell"]:
            break
        largest = impulse
    slope_up = (
        '[{ name = "flat" }, { name = "slope", params = { angle = 10.0, start_x = 1.0, length = 2.5, plateau = 2.0 } }]'
    )
    print(row("slope 10 deg up (2.5 m ramp)", run(slope_up, duration=14.0)), flush=True)
    slope_down = (
        '[{ name = "flat" }, { name = "slope", params = { angle = 10.0, start_x = 1.0, length = 2.5, '
        'plateau = 2.0, direction = "down" } }]'
    )
    print(row("slope 10 deg down (2.5 m ramp)", run(slope_down, duration=14.0)), flush=True)
    low_mu = '[{ name = "flat", params = { friction = 0.4 } }]'
    print(row("friction 0.4, MPC mu 0.6 (default)", run(low_mu)), flush=True)
    print(row("friction 0.4, MPC mu 0.35", run(low_mu, controller_extra=", mu = 0.35")), flush=True)
    for std in (0.005, 0.01):
        rough = (
            f'[{{ name = "flat" }}, {{ name = "heightfield", params = {{ mode = "rough", center = [3.0, 0.0], '
            f"size = [10.0, 4.0], amplitude = {std}, resolution = 0.04 }} }}]"
        )
        print(
            row(f"rough ground, std {std * 100:.1f} cm (about {4 * std * 100:.0f} cm peak to valley)", run(rough)),
            flush=True,
        )
    print(f"\nlargest lateral impulse survived: {largest} N s")


if __name__ == "__main__":
    main()
