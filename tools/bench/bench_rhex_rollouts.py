"""Rollouts per second per core of a 5 s rhex clock-gait trial (physics 1 kHz, gait at 500 Hz).

    uv run python tools/bench/bench_rhex_rollouts.py
"""

from __future__ import annotations

import time

import mujoco
from gaitstack.controller import ControlContext
from gaitstack.robot import RobotDescription
from gaitstack.sim.command_applier import CommandApplier
from gaitstack.sim.state_reader import StateReader
from gaitstack.types import VelocityCommand
from gaitstack.world.builder import build_world
from gaitstack.world.flat import FlatGround, FlatParams
from gaitstack_evo.clock_gait import ClockGait, ClockGaitParams
from gaitstack_robots import robot_folder


def rollout(world, seconds: float = 5.0) -> None:
    data = world.make_data()
    reader, applier = StateReader(world), CommandApplier(world)
    gait = ClockGait(ClockGaitParams(period=0.6, sweep=1.0))
    gait.reset(ControlContext(world.robot, world, 0.001, 0.002), reader.read(data))
    zero = VelocityCommand()
    for _ in range(int(seconds / 0.002)):
        applier.apply(data, gait.compute(reader.read(data), zero))
        mujoco.mj_step(world.model, data, 2)


def main() -> None:
    world = build_world(RobotDescription.from_folder(robot_folder("rhex")), [("flat", FlatGround(FlatParams()))])
    rollout(world, 0.5)
    n = 10
    start = time.perf_counter()
    for _ in range(n):
        rollout(world)
    per = (time.perf_counter() - start) / n
    data = world.make_data()
    start = time.perf_counter()
    mujoco.mj_step(world.model, data, 5000)
    bare = time.perf_counter() - start
    print(f"5 s rhex trial with the gaitstack loop: {per:.3f} s -> {1 / per:.1f} rollouts/s per core")
    print(f"5 s of bare mj_step (no control): {bare:.3f} s -> {1 / bare:.1f} rollouts/s per core (upper bound)")


if __name__ == "__main__":
    main()
