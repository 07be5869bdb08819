"""Procedural fire-scene warehouse rooms: a terrain feature ahead, clutter, smoke and flames.

A scene is a corridor of a warehouse in the robot's frame (the robot at the origin, facing +x, the
floor at z = 0): side walls ``width`` apart and an end wall; ahead at ``boundary_x`` one terrain
feature (a ramp, a staircase, a passage under a collapsed shelf, or nothing); along the walls racks
(``shelf``), boxes, fire hydrants and exit signs; in the air translucent smoke and, low down, flame
look-alikes (smoke hangs as layers under the ceiling, above 1.85 m: a
humanoid's head clears it). Every geom is named ``<class>__<instance>__<part>`` (``scene_classes.geom_name``), so a
label render gives classes and instances directly. Everything is drawn from one seeded generator.

Dimensions (uniform ranges): ramps 8-20 deg over 1.5-3 m; stairs 4-9 steps of 0.10-0.18 m rise and
0.25-0.35 m run; collapsed shelves 1.0-1.45 m above the floor over 1.5-3 m with a 0.8-1.2 m gap
between racks; corridor 3.5-6 m wide; the feature begins 1.0-3.5 m ahead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from gaitstack_perception.scene_classes import TERRAIN_CLASSES, geom_name


@dataclass(frozen=True)
class SceneTruth:
    """What a scene holds ahead of the robot (the ground truth of the terrain classifier).

    terrain: one of TERRAIN_CLASSES
    boundary_x: x where the feature begins [m] (inf for flat)
    slope_deg: ramp angle [deg] (0 when none)
    step_height: stair rise [m] (0 when none)
    clearance: free height under the overhead obstacle [m] (inf when none)
    width: corridor width [m]
    """

    terrain: str
    boundary_x: float
    slope_deg: float = 0.0
    step_height: float = 0.0
    clearance: float = math.inf
    width: float = 4.0


def _quat(euler) -> list[float]:
    """(w, x, y, z) of rotations about the fixed x, y then z axes [rad]."""
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_euler("xyz", list(euler)).as_quat()
    return [w, x, y, z]


def _box(spec_body, name: str, pos, size, rgba, euler=(0.0, 0.0, 0.0)) -> None:
    spec_body.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        pos=list(pos),
        size=list(size),
        rgba=list(rgba),
        quat=_quat(euler),
        contype=1,
        conaffinity=1,
    )


def _grey(rng: np.random.Generator, level: float, spread: float = 0.06) -> list[float]:
    g = float(np.clip(level + rng.uniform(-spread, spread), 0, 1))
    return [g, g * rng.uniform(0.95, 1.05), g * rng.uniform(0.9, 1.05), 1.0]


def build_scene(rng: np.random.Generator, terrain: str | None = None) -> tuple[mujoco.MjSpec, SceneTruth]:
    """A new warehouse scene (MjSpec, with a mocap ``camera_rig`` body holding camera ``eye``) and its truth.

    ``terrain``: one of TERRAIN_CLASSES, or None to draw one uniformly.
    """
    terrain = terrain or str(rng.choice(TERRAIN_CLASSES))
    if terrain not in TERRAIN_CLASSES:
        from gaitstack import GaitstackError

        raise GaitstackError(
            f"unknown terrain class '{terrain}'", where="terrain", choices=TERRAIN_CLASSES, got=terrain
        )
    spec = mujoco.MjSpec()
    spec.compiler.degree = False
    spec.visual.global_.offwidth = 640
    spec.visual.global_.offheight = 480
    spec.visual.headlight.ambient = [0.35, 0.33, 0.3]
    spec.visual.headlight.diffuse = [0.5, 0.48, 0.45]
    world = spec.worldbody
    world.add_light(pos=[2.0, 0.0, 4.0], dir=[0.0, 0.0, -1.0], diffuse=[0.6, 0.55, 0.5], castshadow=False)
    width = float(rng.uniform(3.5, 6.0))
    half = width / 2
    floor_rgba = _grey(rng, 0.45, 0.1)
    world.add_geom(
        name=geom_name("floor", 0, "plane"), type=mujoco.mjtGeom.mjGEOM_PLANE, size=[12.0, 12.0, 0.1], rgba=floor_rgba
    )
    wall_rgba = _grey(rng, 0.62, 0.1)
    for k, side in enumerate((-1, 1)):
        _box(world, geom_name("wall", k, "side"), (4.0, side * (half + 0.1), 1.6), (8.0, 0.1, 1.6), wall_rgba)
    _box(world, geom_name("wall", 2, "end"), (11.0, 0.0, 1.6), (0.1, half + 0.2, 1.6), wall_rgba)
    boundary = math.inf if terrain == "flat" else float(rng.uniform(1.0, 3.5))
    truth = _add_feature(world, rng, terrain, boundary, width)
    _add_clutter(world, rng, width, terrain, boundary)
    rig = world.add_body(name="camera_rig", mocap=True, pos=[0.0, 0.0, 1.3])
    rig.add_camera(name="eye", fovy=58.0, pos=[0.0, 0.0, 0.0])
    return spec, truth


def _add_feature(world, rng: np.random.Generator, terrain: str, x0: float, width: float) -> SceneTruth:
    if terrain == "flat":
        return SceneTruth("flat", math.inf, width=width)
    feature_width = float(min(rng.uniform(1.6, 2.6), width - 0.4))
    hw = feature_width / 2
    if terrain == "slope":
        angle = float(rng.uniform(8.0, 20.0))
        theta = math.radians(angle)
        length = float(rng.uniform(1.5, 3.0))
        rise = length * math.tan(theta)
        slant = length / math.cos(theta)
        thickness = 0.1
        rgba = _grey(rng, 0.5, 0.12)
        cx = x0 + length / 2 + math.sin(theta) * thickness / 2
        cz = rise / 2 - math.cos(theta) * thickness / 2
        _box(world, geom_name("slope", 0, "incline"), (cx, 0, cz), (slant / 2, hw, thickness / 2), rgba, (0, -theta, 0))
        _box(world, geom_name("slope", 0, "top"), (x0 + length + 1.0, 0, rise / 2), (1.0, hw, rise / 2), rgba)
        return SceneTruth("slope", x0, slope_deg=angle, width=width)
    if terrain == "stairs":
        n = int(rng.integers(4, 10))
        rise = float(rng.uniform(0.10, 0.18))
        run = float(rng.uniform(0.25, 0.35))
        rgba = _grey(rng, 0.5, 0.12)
        for k in range(n):
            top = (k + 1) * rise
            _box(
                world,
                geom_name("steps", 0, f"step{k}"),
                (x0 + (k + 0.5) * run, 0, top / 2),
                (run / 2, hw, top / 2),
                rgba,
            )
        _box(
            world,
            geom_name("steps", 0, "landing"),
            (x0 + n * run + 0.75, 0, n * rise / 2),
            (0.75, hw, n * rise / 2),
            rgba,
        )
        return SceneTruth("stairs", x0, step_height=rise, width=width)
    # passage: a shelf collapsed across the corridor, racks on both sides leaving a gap
    clearance = float(rng.uniform(1.0, 1.45))
    length = float(rng.uniform(1.5, 3.0))
    gap = float(rng.uniform(0.8, 1.2))
    board = _grey(rng, 0.35, 0.08)
    board[0] *= 1.25  # rusty
    tilt = float(rng.uniform(-0.08, 0.08))
    _box(
        world,
        geom_name("shelf", 0, "collapsed"),
        (x0 + length / 2, 0, clearance + 0.04),
        (length / 2, hw + 0.3, 0.04),
        board,
        (tilt, 0, 0),
    )
    for k, side in enumerate((-1, 1)):
        y = side * (gap / 2 + 0.25)
        _box(world, geom_name("shelf", 1 + k, "rack"), (x0 + length / 2, y, 0.9), (length / 2, 0.25, 0.9), board)
    return SceneTruth("passage", x0, clearance=clearance, width=width)


def _add_clutter(world, rng: np.random.Generator, width: float, terrain: str, x0: float) -> None:
    half = width / 2
    instance = {"shelf": 3, "hydrant": 0, "exit": 0, "box": 0, "smoke": 0, "flame": 0}

    taken: dict[int, list[tuple[float, float]]] = {-1: [], 1: []}  # per wall: x intervals in use

    def along_wall(near: bool = False, extent: float = 0.0) -> tuple[float, float, int] | None:
        """A spot by a wall; ``near``: within the first 6 m and sometimes out in the corridor, where the
        camera sees it (hydrants and exit signs are rare in view otherwise). ``extent``: the object's
        half length along the wall, which must not overlap what stands there already (racks and boxes
        do not stand inside each other); None when 20 draws found no free stretch."""
        for _ in range(20):
            side = int(rng.choice((-1, 1)))
            if near and rng.random() < 0.4:  # out in the corridor, clear of what stands by the walls
                return float(rng.uniform(1.2, 5.0)), side * float(rng.uniform(0.9, max(half - 0.8, 0.95))), side
            x = float(rng.uniform(0.8, 6.0 if near else 8.5))
            if all(x + extent + 0.05 < a or x - extent - 0.05 > b for a, b in taken[side]):
                taken[side].append((x - extent, x + extent))
                return x, side * (half - 0.35), side
        return None

    for _ in range(int(rng.integers(0, 4))):  # racks: two uprights, three boards
        length, depth, height = float(rng.uniform(0.8, 1.6)), 0.25, float(rng.uniform(1.2, 2.2))
        spot = along_wall(extent=length / 2 + 0.03)
        if spot is None:
            continue
        x, y, side = spot
        k = instance["shelf"] = instance["shelf"] + 1
        rgba = _grey(rng, 0.3, 0.1)
        rgba[2] *= 1.3  # painted steel
        for j, dx in enumerate((-length / 2, length / 2)):
            _box(world, geom_name("shelf", k, f"post{j}"), (x + dx, y, height / 2), (0.03, depth, height / 2), rgba)
        for j in range(3):
            z = 0.15 + j * (height - 0.2) / 2
            _box(world, geom_name("shelf", k, f"board{j}"), (x, y, z), (length / 2, depth, 0.02), rgba)
    for _ in range(int(rng.integers(0, 5))):  # cardboard boxes
        s = float(rng.uniform(0.15, 0.35))
        spot = along_wall(extent=s * math.sqrt(2.0))
        if spot is None:
            continue
        x, y, side = spot
        k = instance["box"] = instance["box"] + 1
        _box(
            world,
            geom_name("box", k, "body"),
            (x, y, s),
            (s, s, s),
            [0.6, 0.45, 0.25, 1.0],
            (0, 0, float(rng.uniform(0, 1))),
        )
    for _ in range(int(rng.integers(0, 4))):  # hydrants: a red body and cap
        spot = along_wall(near=True, extent=0.2)
        if spot is None:
            continue
        x, y, side = spot
        k = instance["hydrant"] = instance["hydrant"] + 1
        red = [float(rng.uniform(0.7, 0.9)), 0.08, 0.06, 1.0]
        world.add_geom(
            name=geom_name("hydrant", k, "body"),
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            pos=[x, y, 0.3],
            size=[0.12, 0.3, 0],
            rgba=red,
        )
        world.add_geom(
            name=geom_name("hydrant", k, "cap"),
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            pos=[x, y, 0.62],
            size=[0.12, 0, 0],
            rgba=red,
        )
        world.add_geom(
            name=geom_name("hydrant", k, "nozzle"),
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            pos=[x, y - 0.14 * (1 if y > 0 else -1), 0.42],
            size=[0.05, 0.06, 0],
            rgba=red,
            quat=_quat([math.pi / 2, 0, 0]),
        )
    for _ in range(int(rng.integers(0, 3))):  # exit signs: green panels on the walls, low enough to be seen
        x = float(rng.uniform(1.5, 6.0))
        side = int(rng.choice((-1, 1)))
        k = instance["exit"] = instance["exit"] + 1
        _box(
            world,
            geom_name("exit", k, "sign"),
            (x, side * (half - 0.02), float(rng.uniform(0.9, 1.8))),
            (0.2, 0.01, 0.1),
            [0.1, 0.75, 0.25, 1.0],
        )
    for _ in range(int(rng.integers(0, 4))):  # smoke: translucent grey layers under the ceiling, no collision
        k = instance["smoke"] = instance["smoke"] + 1
        r = float(rng.uniform(0.4, 1.0))
        world.add_geom(
            name=geom_name("smoke", k, "cloud"),
            type=mujoco.mjtGeom.mjGEOM_ELLIPSOID,
            pos=[float(rng.uniform(1.0, 8.0)), float(rng.uniform(-half, half)), float(rng.uniform(2.1, 2.9))],
            size=[r, r * 0.8, 0.25],
            rgba=[0.45, 0.45, 0.45, float(rng.uniform(0.25, 0.55))],
            contype=0,
            conaffinity=0,
        )
    for _ in range(int(rng.integers(0, 3))):  # flame look-alikes: orange, emissive, by the walls
        spot = along_wall(extent=0.15)
        if spot is None:
            continue
        x, y, side = spot
        k = instance["flame"] = instance["flame"] + 1
        world.add_geom(
            name=geom_name("flame", k, "fire"),
            type=mujoco.mjtGeom.mjGEOM_ELLIPSOID,
            pos=[x, y, 0.25],
            size=[0.15, 0.15, 0.3],
            rgba=[1.0, float(rng.uniform(0.35, 0.6)), 0.05, 0.85],
            contype=0,
            conaffinity=0,
        )
