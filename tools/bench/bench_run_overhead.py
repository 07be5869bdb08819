"""Overhead of the gaitstack run loop over a bare ``mujoco.mj_step`` loop, in one process.

A 10 s ``pd-hold`` stand of ``a1`` at 1 kHz physics is run (a) as a bare loop of ``mj_step`` on the
very model gaitstack compiled, with the PD servos set once, and (b) through ``Stack.run`` (state
read, task, controller, recorder and fall check every control tick; MuJoCo steps in between), with
``write=False`` (the loop alone) and with the run folder written (metrics, time series, 4 plots).
Variants alternate, repeated; medians and ratios are printed as a Markdown table.

    uv run python tools/bench/bench_run_overhead.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import platform
import statistics
import tempfile
import time

import mujoco
from gaitstack import api
from gaitstack.sim.command_applier import CommandApplier
from gaitstack.types import JointCommand

MANIFEST = """
name = "bench-pd-hold"
[robot]
name = "a1"
[controller]
name = "pd-hold"
[task]
name = "stand"
params = {{ duration = 10.0 }}
[run]
physics_dt = 0.001
control_dt = {control_dt}
plots = {plots}
"""


def bare_loop(stack) -> float:
    world = stack.world
    data = world.make_data()
    robot = world.robot
    CommandApplier(world).apply(data, JointCommand.position(robot.pose("stand"), robot.kp, robot.kd))
    model = world.model
    start = time.perf_counter()
    for _ in range(10_000):
        mujoco.mj_step(model, data)
    return time.perf_counter() - start


def gaitstack_run(control_dt: float, write: bool) -> tuple[float, float]:
    """(wall time of Stack.run, ticks) for one fresh stack."""
    stack = api.build(api.loads_manifest(MANIFEST.format(control_dt=control_dt, plots="true" if write else "false")))
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        result = stack.run(out, write=write)
        wall = time.perf_counter() - start
    assert not result.fell
    return wall, result.metrics["ticks"]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    stack = api.build(api.loads_manifest(MANIFEST.format(control_dt=0.002, plots="false")))
    times: dict[str, list[float]] = {k: [] for k in ("bare", "loop-2ms", "loop-1ms", "loop-10ms", "folder-2ms")}
    for _ in range(args.repeats):
        times["bare"].append(bare_loop(stack))
        times["loop-2ms"].append(gaitstack_run(0.002, write=False)[0])
        times["loop-1ms"].append(gaitstack_run(0.001, write=False)[0])
        times["loop-10ms"].append(gaitstack_run(0.010, write=False)[0])
        times["folder-2ms"].append(gaitstack_run(0.002, write=True)[0])
    med = {k: statistics.median(v) for k, v in times.items()}
    print(
        f"machine: {platform.processor() or platform.machine()}, {platform.python_version()}, mujoco {mujoco.__version__}"
    )
    print(f"repeats: {args.repeats} (alternating); 10 s simulated at physics_dt = 1 ms\n")
    print("| variant | median wall [s] | ratio to bare mj_step |")
    print("|---|---|---|")
    labels = {
        "bare": "bare `mj_step` loop, same model",
        "loop-2ms": "`Stack.run(write=False)`, control_dt 2 ms",
        "loop-1ms": "`Stack.run(write=False)`, control_dt 1 ms",
        "loop-10ms": "`Stack.run(write=False)`, control_dt 10 ms (PD still at 1 kHz in MuJoCo)",
        "folder-2ms": "`Stack.run` + run folder and plots, control_dt 2 ms",
    }
    for key, label in labels.items():
        print(f"| {label} | {med[key]:.3f} | {med[key] / med['bare']:.2f}x |")


if __name__ == "__main__":
    main()
