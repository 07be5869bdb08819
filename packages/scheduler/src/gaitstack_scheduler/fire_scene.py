"""The fire-scene course: a warehouse corridor with a ramp, a staircase and a low passage in a row.

Dimensions are the method's (the humanoid course it crosses), in the order met along +x:

=================  =========================================================================
ramp               15 deg up to 0.4 m, a 1.41 m top, 15 deg down: 4.4 m long, 1.4 m wide
staircase          9 steps of 0.15 m up (1.35 m high), a 1.4 m landing, 8 down: 14 m, 2 m wide
narrow passage     3 m long, 0.8 m wide, 1.6 m high (side walls and a ceiling)
=================  =========================================================================

with ``gap`` m of flat floor before, between and after the features. The corridor is ``width``
wide between walls; racks (``shelf``) fill the floor beside the ramp and the stairs up to the
walls (0.1 m from their edges), so the features cannot be walked round, and fire hydrants and exit
signs stand along the walls (drawn from the world's seeded generator). The corridor is open at its
end (a wall across it would read as a dead end). Geoms are named ``<class>__<instance>__<part>``
(gaitstack-perception's ``scene_classes``), so a label render reads the classes: ``slope``,
``steps``, ``shelf``, ``hydrant``, ``exit``, ``wall``, ``debris`` (the passage's ceiling).

The ramp, the stairs and the passage's ceiling are the built-in ``slope``, ``stairs`` and
``overhead-bar`` features (through the registry), so their heights are the built-ins'.
``FireSceneParams.course_features`` lists (start, end, terrain class) for the course judges.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from gaitstack import Params, Terrain, add_static_box, get_registry
from pydantic import Field

RAMP_ANGLE = 15.0  # [deg]
RAMP_HEIGHT = 0.4  # [m]
RAMP_LENGTH = 4.4  # [m] up, top, down
RAMP_WIDTH = 1.4
STEP_HEIGHT, STEP_COUNT = 0.15, 9
STAIRS_LENGTH, STAIRS_WIDTH, STAIRS_LANDING = 14.0, 2.0, 1.4
PASSAGE_LENGTH, PASSAGE_WIDTH, PASSAGE_HEIGHT = 3.0, 0.8, 1.6

RACK_GAP = 0.1  # [m] between a feature's edge and the rack beside it: the lane stays wider than a
# passage (depth-geometry's passage_width 1.4 m) but too narrow a strip to walk past the feature in
SHELF_RGBA = (0.55, 0.35, 0.2, 1.0)
WALL_RGBA = (0.5, 0.5, 0.48, 1.0)


class FireSceneParams(Params):
    start_x: float = Field(3.0, description="x where the ramp begins [m]")
    gap: float = Field(3.0, gt=0, description="flat floor between the features [m]")
    width: float = Field(4.0, ge=2.5, description="corridor width between the walls [m]")
    wall_height: float = Field(2.6, gt=1.7, description="corridor wall height [m]")
    clutter: bool = Field(True, description="racks beside the features, hydrants and exit signs")
    friction: float = Field(1.0, gt=0, description="sliding friction of every surface [-]")

    @property
    def ramp_run(self) -> float:
        return RAMP_HEIGHT / math.tan(math.radians(RAMP_ANGLE))

    @property
    def step_depth(self) -> float:
        return (STAIRS_LENGTH - STAIRS_LANDING) / (2 * STEP_COUNT - 1)

    @property
    def stairs_x(self) -> float:
        return self.start_x + RAMP_LENGTH + self.gap

    @property
    def passage_x(self) -> float:
        return self.stairs_x + STAIRS_LENGTH + self.gap

    @property
    def end_x(self) -> float:
        """x where the course ends: a gap past the passage [m]."""
        return self.passage_x + PASSAGE_LENGTH + self.gap

    def course_features(self) -> list[tuple[float, float, str]]:
        """(start, end, terrain class) of the three features along x [m]."""
        return [
            (self.start_x, self.start_x + RAMP_LENGTH, "slope"),
            (self.stairs_x, self.stairs_x + STAIRS_LENGTH, "stairs"),
            (self.passage_x, self.passage_x + PASSAGE_LENGTH, "passage"),
        ]

    def parts(self) -> list[tuple[str, str, Params]]:
        """(terrain name, label prefix, its params) of the built-in features the course is made of."""
        reg = get_registry()

        def params(name: str, **values) -> Params:
            return reg.get("terrains", name).params.model_validate({"friction": self.friction, **values})

        top = RAMP_LENGTH - 2 * self.ramp_run
        down_x = self.stairs_x + STEP_COUNT * self.step_depth + STAIRS_LANDING
        common = dict(step_height=STEP_HEIGHT, step_depth=self.step_depth, width=STAIRS_WIDTH)
        return [
            (
                "slope",
                "slope__0__up_",
                params(
                    "slope", angle=RAMP_ANGLE, start_x=self.start_x, length=self.ramp_run, plateau=top, width=RAMP_WIDTH
                ),
            ),
            (
                "slope",
                "slope__0__down_",
                params(
                    "slope",
                    angle=RAMP_ANGLE,
                    start_x=self.start_x + self.ramp_run + top,
                    length=self.ramp_run,
                    plateau=0.0,
                    width=RAMP_WIDTH,
                    direction="down",
                ),
            ),
            (
                "stairs",
                "steps__1__up_",
                params("stairs", count=STEP_COUNT, start_x=self.stairs_x, landing=STAIRS_LANDING, **common),
            ),
            (
                "stairs",
                "steps__1__down_",
                params("stairs", count=STEP_COUNT, start_x=down_x, landing=0.0, direction="down", **common),
            ),
            (
                "overhead-bar",
                "debris__0__ceiling_",
                params(
                    "overhead-bar",
                    x=self.passage_x + PASSAGE_LENGTH / 2,
                    clearance=PASSAGE_HEIGHT,
                    depth=PASSAGE_LENGTH,
                    thickness=0.1,
                    width=self.width,
                ),
            ),
        ]


class FireScene(Terrain):
    """The fire-scene course (module docstring)."""

    name = "fire-scene"

    def __init__(self, params: FireSceneParams) -> None:
        self.params = params
        reg = get_registry()
        self._parts = [(prefix, reg.get("terrains", name).factory(p)) for name, prefix, p in params.parts()]
        self._solids: list[tuple[float, float, float, float, float]] = []  # (x0, x1, y0, y1, top) [m], by add_to

    def _box(self, spec: mujoco.MjSpec, name: str, center, half, rgba) -> None:
        """A static box, its footprint and top kept for ``height_at``."""
        add_static_box(spec, name, center, half, self.params.friction, rgba=rgba)
        (cx, cy, cz), (hx, hy, hz) = center, half
        self._solids.append((cx - hx, cx + hx, cy - hy, cy + hy, cz + hz))

    def add_to(self, spec: mujoco.MjSpec, rng: np.random.Generator, prefix: str) -> None:
        p = self.params
        self._solids.clear()
        for part_prefix, terrain in self._parts:
            terrain.add_to(spec, rng, part_prefix)
        half = p.width / 2
        x0, x1 = p.start_x - p.gap, p.end_x
        for side, sign in (("left", 1.0), ("right", -1.0)):  # the corridor walls
            self._box(
                spec,
                f"wall__0__{side}",
                ((x0 + x1) / 2, sign * (half + 0.1), p.wall_height / 2),
                ((x1 - x0) / 2, 0.1, p.wall_height / 2),
                rgba=WALL_RGBA,
            )
        # the passage's side walls, up to its ceiling
        px = p.passage_x + PASSAGE_LENGTH / 2
        side_w = (p.width - PASSAGE_WIDTH) / 2
        for side, sign in (("left", 1.0), ("right", -1.0)):
            self._box(
                spec,
                f"wall__1__passage_{side}",
                (px, sign * (PASSAGE_WIDTH / 2 + side_w / 2), PASSAGE_HEIGHT / 2),
                (PASSAGE_LENGTH / 2, side_w / 2, PASSAGE_HEIGHT / 2),
                rgba=WALL_RGBA,
            )
        if p.clutter:
            self._add_clutter(spec, rng)

    def _add_clutter(self, spec: mujoco.MjSpec, rng: np.random.Generator) -> None:
        """Racks beside the ramp and the stairs (they close the way round), hydrants and exit signs."""
        p = self.params
        half = p.width / 2
        shelf = 0
        for x_start, length, feature_w in (
            (p.start_x, RAMP_LENGTH, RAMP_WIDTH),
            (p.stairs_x, STAIRS_LENGTH, STAIRS_WIDTH),
        ):
            depth = half - feature_w / 2 - RACK_GAP
            height = float(rng.uniform(1.8, 2.4))
            for sign in (1.0, -1.0):
                self._box(
                    spec,
                    f"shelf__{shelf}__rack",
                    (x_start + length / 2, sign * (feature_w / 2 + RACK_GAP + depth / 2), height / 2),
                    (length / 2, depth / 2, height / 2),
                    rgba=SHELF_RGBA,
                )
                shelf += 1
        gaps = [
            (p.start_x - p.gap, p.start_x),
            (p.start_x + RAMP_LENGTH, p.stairs_x),
            (p.stairs_x + STAIRS_LENGTH, p.passage_x),
            (p.passage_x + PASSAGE_LENGTH, p.end_x),
        ]
        for k, (a, b) in enumerate(gaps):  # on the flat floor between features, against a wall
            sign = 1.0 if rng.random() < 0.5 else -1.0
            x = float(rng.uniform(a + 0.3, b - 0.3))
            spec.worldbody.add_geom(
                name=f"hydrant__{k}__body",
                type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                pos=[x, sign * (half - 0.15), 0.35],
                size=[0.1, 0.35, 0],
                rgba=[0.8, 0.05, 0.05, 1.0],
                contype=1,
                conaffinity=1,
            )
            self._solids.append((x - 0.1, x + 0.1, sign * (half - 0.15) - 0.1, sign * (half - 0.15) + 0.1, 0.7))
            self._box(
                spec,
                f"exit__{k}__sign",
                (float(rng.uniform(a, b)), -sign * (half - 0.02), 2.2),
                (0.25, 0.02, 0.1),
                rgba=(0.05, 0.7, 0.2, 1.0),
            )

    def height_at(self, x: float, y: float) -> float:
        """The ramp's and the stairs' surface, and the tops of the walls, racks and hydrants (the
        passage's ceiling is overhead, as the overhead-bar's is)."""
        tops = [top for x0, x1, y0, y1, top in self._solids if x0 <= x <= x1 and y0 <= y <= y1]
        return max([t.height_at(x, y) for _, t in self._parts] + tops)
