"""Registers the built-in reward machines (trot, bound, pace)."""

from __future__ import annotations

from pathlib import Path

import gaitstack
from gaitstack import NoParams

from gaitstack_reward_machines.reward_machine import RewardMachine

MACHINE_DIR = Path(__file__).parent / "machines"


@gaitstack.hookimpl
def gaitstack_reward_machines():
    for path in sorted(MACHINE_DIR.glob("*.toml")):
        yield gaitstack.RewardMachineSpec(
            path.stem,
            f"contact-pattern machine for the {path.stem}",
            factory=lambda p, _path=path: RewardMachine.from_file(_path),
            params=NoParams,
        )
