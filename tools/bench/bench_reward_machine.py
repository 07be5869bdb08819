"""Cost of the reward-machine layer against the physics it rides on.

Per environment step: the machine's step + observation for a batch of B environments, divided by B,
against one control step of aliengo in MuJoCo (4 physics steps of 1 ms, a 250 Hz policy), measured
in the same process.

    uv run python tools/bench/bench_reward_machine.py
"""

from __future__ import annotations

import time

import mujoco
import numpy as np
from gaitstack.robot import RobotDescription
from gaitstack.world.builder import build_world
from gaitstack.world.flat import FlatGround, FlatParams
from gaitstack_reward_machines.plugin import MACHINE_DIR
from gaitstack_reward_machines.reward_machine import RewardMachine, VectorRewardMachine
from gaitstack_robots import robot_folder


def main() -> None:
    world = build_world(RobotDescription.from_folder(robot_folder("aliengo")), [("flat", FlatGround(FlatParams()))])
    data = world.make_data()
    start = time.perf_counter()
    for _ in range(500):
        mujoco.mj_step(world.model, data, 4)
    physics = (time.perf_counter() - start) / 500
    machine = RewardMachine.from_file(MACHINE_DIR / "trot.toml")
    rng = np.random.default_rng(0)
    print(f"aliengo control step (4 x mj_step): {physics * 1e6:.1f} us\n")
    print("| batch | machine step + observation per batch [us] | per environment [us] | share of the physics step |")
    print("|---|---|---|---|")
    for batch in (1, 64, 1024):
        rm = VectorRewardMachine(machine, batch)
        contacts = rng.random((200, batch, 4)) < 0.5
        start = time.perf_counter()
        for c in contacts:
            rm.step(c)
            rm.observation()
        per_batch = (time.perf_counter() - start) / len(contacts)
        print(
            f"| {batch} | {per_batch * 1e6:.1f} | {per_batch / batch * 1e6:.2f} | "
            f"{100 * per_batch / batch / physics:.1f} % |"
        )


if __name__ == "__main__":
    main()
