"""The classes perception reports.

Object classes (COCO categories, the published table's six): every geom of a generated scene is named
``<class>__<instance>__<part>`` so that labels map to a class and an instance without a side table.
Terrain classes: what lies ahead of the robot, the gait scheduler's input.
"""

from __future__ import annotations

OBJECT_CLASSES: tuple[str, ...] = ("floor", "slope", "steps", "shelf", "hydrant", "exit")
"""COCO category ids are 1 + the index here."""

THING_CLASSES: tuple[str, ...] = ("shelf", "hydrant", "exit")
"""Countable objects (COCO's "things"): their instances are grouped by votes for a centre, since one
of them may be seen in several pieces; the rest of OBJECT_CLASSES are surfaces, cut into connected
regions."""

BACKGROUND_CLASSES: tuple[str, ...] = ("wall", "box", "smoke", "flame", "debris")
"""Geoms that are labelled but belong to no category (background for COCO)."""

TERRAIN_CLASSES: tuple[str, ...] = ("flat", "slope", "stairs", "passage")
"""The terrain ahead: flat floor, a ramp, a staircase, a passage under an overhead obstacle."""

WALKABLE_CLASSES: tuple[str, ...] = ("floor", "slope", "steps")
"""Surfaces a legged robot can stand on: the ground truth of the passable region."""


def geom_name(cls: str, instance: int, part: str) -> str:
    """The name a scene gives a geom: ``shelf__3__board2``."""
    return f"{cls}__{instance}__{part}"


def parse_geom_name(name: str) -> tuple[str, int] | None:
    """(class, instance) of a scene geom's name, None for geoms that are not a scene's (a robot's)."""
    parts = name.split("__")
    if len(parts) != 3 or not parts[1].isdigit():
        return None
    return parts[0], int(parts[1])


def check_class_names(names: list[str] | tuple[str, ...], where: str = "classes") -> None:
    """Refuse unknown object class names (a prompt list, an evaluation subset) with the valid ones."""
    from gaitstack import GaitstackError

    for name in names:
        if name not in OBJECT_CLASSES:
            raise GaitstackError(f"unknown class '{name}'", where=where, choices=OBJECT_CLASSES, got=name)
