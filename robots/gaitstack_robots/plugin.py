"""Registers every robot folder of this distribution with gaitstack."""

from __future__ import annotations

import tomllib
from pathlib import Path

import gaitstack

ROBOT_NAMES = ("a1", "aliengo", "humanoid22", "rhex", "quadruped-ctrnn", "biped")

_PACKAGE = Path(__file__).resolve().parent


def robot_folder(name: str) -> Path:
    """The folder of robot ``name``: inside the package in a wheel, beside it in the source tree."""
    for candidate in (_PACKAGE / "models" / name, _PACKAGE.parent / name):
        if (candidate / "robot.toml").is_file():
            return candidate
    raise FileNotFoundError(f"robot folder '{name}' not found under {_PACKAGE}")


@gaitstack.hookimpl
def gaitstack_robots():
    for name in ROBOT_NAMES:
        folder = robot_folder(name)
        summary = tomllib.loads((folder / "robot.toml").read_text()).get("summary", name)
        yield gaitstack.RobotSpec(name, summary, folder)
