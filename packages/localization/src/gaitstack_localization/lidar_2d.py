"""``lidar-2d``: a planar laser scanner, rays cast by ``mujoco.mj_multiRay``.

The scan plane is the mount body's x-y plane through ``mount_position`` [m] (in that body's frame),
rotated by ``mount_yaw`` [deg]; beam k points at ``angle_min + k * resolution`` about the body's z
axis. Each scan: one ``mj_multiRay`` from the mount point, excluding the mount body and, after the
cast, hits on any other geom of the robot (its legs cross the plane): those read as no return, as a
real scanner's self-hits are masked. Ranges beyond ``range_max`` or below ``range_min`` are no
return (``inf``); Gaussian noise ``range_sigma`` [m] and a ``dropout`` share of no-returns are
applied to the rest, from the sensor's RNG stream. Defaults are a Hokuyo UTM-30LX's: 270 deg,
0.25 deg, 0.1-30 m, 40 Hz (here 20 Hz), 1 cm noise.

Reading: ``ranges`` (n,) float32 [m] (inf: no return), ``angles`` (n,) [rad] in the mount frame,
``t`` [s], ``range_max`` [m], ``mount`` (3,): the scanner's x, y [m] and yaw [rad] in the robot's base frame (where a
localiser puts the beams' origin), ``mount_z`` [m] its height in that frame, and ``pose`` (4,): the mount's world x, y, yaw [rad] and z —
ground truth for scoring a localiser, never for the localiser itself.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np
from gaitstack import GaitstackError, Params, Sensor
from pydantic import Field, model_validator

if TYPE_CHECKING:
    from gaitstack import RobotDescription, World


class Lidar2DParams(Params):
    fov: float = Field(270.0, gt=0, le=360, description="field of view [deg], centred on the mount's x axis")
    resolution: float = Field(0.25, gt=0.01, le=10, description="angle between beams [deg]")
    range_min: float = Field(0.1, ge=0, description="closest return [m]")
    range_max: float = Field(30.0, gt=0, le=1000, description="farthest return [m]")
    rate_hz: float = Field(20.0, gt=0, le=200, description="scans per second [Hz]")
    record_hz: float = Field(1.0, ge=0, le=200, description="scans per second kept in the run folder")
    mount_body: str = Field("", description="body the scanner is fixed to; default the robot's base body")
    mount_position: tuple[float, float, float] = Field((0.1, 0.0, 0.12), description="in the mount body [m]")
    mount_yaw: float = Field(0.0, description="scanner yaw in the mount body [deg]")
    range_sigma: float = Field(0.01, ge=0, description="range noise, 1 sigma [m]")
    dropout: float = Field(0.0, ge=0, le=1, description="share of beams with no return")

    @model_validator(mode="after")
    def _ranges(self) -> Lidar2DParams:
        if self.range_min >= self.range_max:
            raise ValueError(f"range_min ({self.range_min} m) must be below range_max ({self.range_max} m)")
        if self.fov / self.resolution > 20_000:
            raise ValueError(f"{self.fov / self.resolution:.0f} beams per scan; at most 20000")
        return self


class Lidar2D(Sensor):
    def __init__(self, params: Lidar2DParams) -> None:
        self.p = params
        self.rate_hz, self.record_hz = params.rate_hz, params.record_hz
        n = int(round(params.fov / params.resolution)) + (0 if params.fov >= 360 else 1)
        start = -math.radians(params.fov) / 2
        self.angles = (start + np.arange(n) * math.radians(params.resolution)).astype(np.float64)
        self.site_name = "gaitstack_lidar2d"
        self._rng = np.random.default_rng(0)

    def attach(self, spec: mujoco.MjSpec, robot: RobotDescription, rng: np.random.Generator) -> None:
        name = self.p.mount_body or robot.config.base_body
        body = spec.body(name)
        if body is None:
            raise GaitstackError(
                f"mount body '{name}' is not in robot '{robot.name}'",
                where="sensors.params.mount_body",
                choices=[b.name for b in spec.bodies if b.name],
                got=name,
            )
        self.site_name = f"gaitstack_lidar2d_{len(spec.sites)}"
        yaw = math.radians(self.p.mount_yaw)
        body.add_site(
            name=self.site_name, pos=list(self.p.mount_position), quat=[math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)]
        )
        self._rng = rng

    def reset(self, world: World) -> None:
        model = world.model
        self._site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, self.site_name)
        self._body = int(model.site_bodyid[self._site])
        self._base = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, world.robot.config.base_body)
        self._robot_geom = np.zeros(model.ngeom, dtype=bool)
        self._robot_geom[world.indices.robot_geoms] = True
        n = len(self.angles)
        self._local = np.column_stack([np.cos(self.angles), np.sin(self.angles), np.zeros(n)])  # (n, 3)
        self._vec = np.zeros(3 * n)
        self._dist = np.zeros(n)
        self._geom = np.zeros(n, dtype=np.int32)

    def read(self, world: World, data: mujoco.MjData) -> dict[str, np.ndarray]:
        rot = data.site_xmat[self._site].reshape(3, 3)
        origin = data.site_xpos[self._site].copy()
        self._vec[:] = (self._local @ rot.T).ravel()
        mujoco.mj_multiRay(
            world.model,
            data,
            origin,
            self._vec,
            None,
            1,
            self._body,
            self._geom,
            self._dist,
            None,
            len(self.angles),
            self.p.range_max,
        )
        ranges = self._dist.copy()
        hit = self._geom >= 0
        own = np.zeros_like(hit)
        own[hit] = self._robot_geom[self._geom[hit]]
        ranges[~hit | own | (ranges < self.p.range_min) | (ranges > self.p.range_max)] = np.inf
        valid = np.isfinite(ranges)
        if self.p.range_sigma > 0:
            ranges[valid] += self.p.range_sigma * self._rng.standard_normal(int(valid.sum()))
        if self.p.dropout > 0:
            ranges[self._rng.random(len(ranges)) < self.p.dropout] = np.inf
        yaw = math.atan2(rot[1, 0], rot[0, 0])
        base_rot = data.xmat[self._base].reshape(3, 3)
        rel = base_rot.T @ (origin - data.xpos[self._base])
        mount_yaw = math.remainder(yaw - math.atan2(base_rot[1, 0], base_rot[0, 0]), 2 * math.pi)
        return {
            "ranges": ranges.astype(np.float32),
            "angles": self.angles.astype(np.float32),
            "t": np.array(data.time),
            "mount": np.array([rel[0], rel[1], mount_yaw]),
            "mount_z": np.array(rel[2]),
            "range_max": np.array(self.p.range_max),
            "pose": np.array([origin[0], origin[1], yaw, origin[2]]),
        }

    def metrics(self) -> dict[str, Any]:
        return {"beams": len(self.angles), "range_max_m": self.p.range_max}
