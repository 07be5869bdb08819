"""Rollouts per second per core of a 5 s rhex clock-gait trial, side by side:

* the gaitstack loop (StateReader -> ClockGait -> CommandApplier -> mj_step) at 1 kHz physics;
* ``mujoco.rollout`` of the precomputed open-loop controls (no steering, one thread) at 1, 2 and 4 ms
  physics — what an optimiser of the open-loop gait can use;
* bare ``mj_step`` of the same model at 1 ms (no control at all);
* steered corridor trials (``tune-gait``'s trial: run-up 1 m, 3 m measured) through the gaitstack loop
  (steered every tick) and through the fast path (``gaitstack_evo.steered_rollout``: open-loop chunks
  in ``mujoco.rollout``, steered every 20 or 100 ms), as 5 s of simulated trial per wall second.

    uv run python tools/bench/bench_rhex_rollouts.py
"""

from __future__ import annotations

import time

import mujoco
import numpy as np
from gaitstack.controller import ControlContext
from gaitstack.robot import RobotDescription
from gaitstack.sim.command_applier import CommandApplier
from gaitstack.sim.state_reader import StateReader
from gaitstack.types import VelocityCommand
from gaitstack.world.builder import build_world
from gaitstack.world.flat import FlatGround, FlatParams
from gaitstack_evo.clock_gait import ClockGait, ClockGaitParams
from gaitstack_evo.open_loop_rollout import clock_gait_controls, rollout_controls
from gaitstack_evo.rhex_trials import RhexTrialRunner, TrialParams
from gaitstack_robots import robot_folder

GAIT = ClockGaitParams(period=0.6, sweep=1.0)


def loop_rollout(world, seconds: float = 5.0) -> float:
    data = world.make_data()
    reader, applier = StateReader(world), CommandApplier(world)
    gait = ClockGait(GAIT)
    gait.reset(ControlContext(world.robot, world, 0.001, 0.002), reader.read(data))
    zero = VelocityCommand()
    for _ in range(int(seconds / 0.002)):
        applier.apply(data, gait.compute(reader.read(data), zero))
        mujoco.mj_step(world.model, data, 2)
    return float(data.qpos[0])


def main() -> None:
    robot = RobotDescription.from_folder(robot_folder("rhex"))
    world = build_world(robot, [("flat", FlatGround(FlatParams()))], physics_dt=0.001)
    loop_rollout(world, 0.5)
    n = 10
    start = time.perf_counter()
    for _ in range(n):
        x_loop = loop_rollout(world)
    per = (time.perf_counter() - start) / n
    rows = [("gaitstack loop", "1 ms", 1 / per, x_loop)]
    for dt in (0.001, 0.002, 0.004):
        w = build_world(robot, [("flat", FlatGround(FlatParams()))], physics_dt=dt)
        controls = clock_gait_controls(w, GAIT, 5.0, max(0.002, dt))
        batch = np.repeat(controls[None], 20, axis=0)
        rollout_controls(w, batch[:1])
        start = time.perf_counter()
        states = rollout_controls(w, batch, threads=1)
        rate = 20 / (time.perf_counter() - start)
        rows.append(("mujoco.rollout, open loop", f"{dt * 1e3:.0f} ms", rate, float(states[0, -1, 1])))
    data = world.make_data()
    start = time.perf_counter()
    mujoco.mj_step(world.model, data, 5000)
    rows.append(("bare mj_step, no control", "1 ms", 1 / (time.perf_counter() - start), float(data.qpos[0])))
    trial_rows = []
    gait = GAIT
    for label, extra in (
        ("steered trial, gaitstack loop (steering every 2 ms tick)", {"fast_path": False}),
        ("steered trial, fast path, steering every 20 ms", {"fast_path": True, "steer_period": 0.02}),
        ("steered trial, fast path, steering every 100 ms", {"fast_path": True, "steer_period": 0.1}),
    ):
        runner = RhexTrialRunner(robot, TrialParams(corridor_length=3.0, **extra))
        runner.run(gait)
        start = time.perf_counter()
        result = runner.run(gait)
        wall = time.perf_counter() - start
        simulated = 4.0 / result.speed if result.status == "done" else float("nan")  # ~ run-up + corridor time
        trial_rows.append((label, "1 ms", simulated / wall / 5.0, result.speed, result.specific_resistance))
    print("| form | physics step | 5 s rollouts/s per core | x after 5 s [m] |")
    print("|---|---|---|---|")
    for form, dt, rate, x in rows:
        print(f"| {form} | {dt} | {rate:.1f} | {x:.3f} |")
    print("\n| corridor trial | physics step | 5 s of trial per second per core | speed [m/s] | specific resistance |")
    print("|---|---|---|---|---|")
    for form, dt, rate, speed, sr in trial_rows:
        print(f"| {form} | {dt} | {rate:.1f} | {speed:.4f} | {sr:.4f} |")


if __name__ == "__main__":
    main()
