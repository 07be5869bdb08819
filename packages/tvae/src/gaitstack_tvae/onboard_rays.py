"""The student's onboard sensors as ray patterns cast with ``mujoco.mj_multiRay``: a 24 x 32 depth image and a
45-bin terrain lidar, for a batch of robots (training) and for one (the run loop's sensors).

Both are fixed to the base body at ``mount`` [m] (base frame), pitched down by ``pitch`` [deg], and cast from
there, excluding the base body (MuJoCo's ``bodyexclude``; the legs, seen by a real camera too, are hit).

Depth (the method's 24 x 32 depth camera, 0.3-3 m): a pinhole of ``hfov`` x ``vfov`` (RealSense D435's depth
87 x 58 deg), 32 columns by 24 rows, ray k through pixel centre (u, v):

    d = R_pitch (1, -tan(hfov / 2) (2 (u + 0.5) / 32 - 1), -tan(vfov / 2) (2 (v + 0.5) / 24 - 1))    (x forward)

reading the distance along each ray clipped to [near, far] (no hit: far), divided by far (values in [0.1, 1]).

Terrain lidar (the method's "45 bins at 0.1 m over 0.6-5 m"; read here as a planar scanner in the sagittal
plane whose 45 beams would meet flat ground at 0.6, 0.7, ..., 5.0 m ahead of the mount at the nominal mount
height ``h0``): beam k points down at atan(h0 / x_k); the reading is the height of the hit point relative to
the nominal ground, ``z_hit - (z_mount - h0)`` expressed in the base's heading frame, clipped to +-1 m (no hit
within range: 0, flat). Over flat ground at the nominal height every bin reads 0; a step 10 cm up reads 0.1 from
its edge on; a gap reads negative.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from gaitstack import Params
from pydantic import Field


class DepthRaysParams(Params):
    rows: int = Field(24, ge=2, le=240, description="image rows")
    cols: int = Field(32, ge=2, le=320, description="image columns")
    hfov: float = Field(87.0, gt=1, lt=170, description="horizontal field of view [deg] (D435 depth: 87)")
    vfov: float = Field(58.0, gt=1, lt=170, description="vertical field of view [deg] (D435 depth: 58)")
    near: float = Field(0.3, ge=0, description="closest range [m]")
    far: float = Field(3.0, gt=0, description="farthest range [m]; no hit reads far")
    mount: tuple[float, float, float] = Field((0.25, 0.0, 0.05), description="camera position in the base frame [m]")
    pitch: float = Field(30.0, ge=-90, le=90, description="camera pitched down by this [deg]")


class TerrainLidarParams(Params):
    bins: int = Field(45, ge=2, le=400, description="beams (bins)")
    first: float = Field(0.6, gt=0, description="flat-ground distance ahead of the first beam [m]")
    spacing: float = Field(0.1, gt=0, description="flat-ground distance between beams [m]")
    nominal_height: float = Field(0.3, gt=0, description="mount height above flat ground the pattern is laid for [m]")
    mount: tuple[float, float, float] = Field((0.2, 0.0, 0.0), description="scanner position in the base frame [m]")
    range_max: float = Field(6.0, gt=0, description="farthest return [m]")


def depth_directions(p: DepthRaysParams) -> np.ndarray:
    """(rows * cols, 3) unit ray directions in the base frame, row-major from the top-left pixel."""
    u = (np.arange(p.cols) + 0.5) / p.cols * 2.0 - 1.0
    v = (np.arange(p.rows) + 0.5) / p.rows * 2.0 - 1.0
    y = -math.tan(math.radians(p.hfov) / 2) * u
    z = -math.tan(math.radians(p.vfov) / 2) * v
    yy, zz = np.meshgrid(y, z)  # (rows, cols)
    d = np.stack([np.ones_like(yy), yy, zz], axis=-1).reshape(-1, 3)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    c, s = math.cos(math.radians(p.pitch)), math.sin(math.radians(p.pitch))
    pitch_down = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])  # about +y: x tips toward -z
    return d @ pitch_down.T


def lidar_directions(p: TerrainLidarParams) -> np.ndarray:
    """(bins, 3) unit beam directions in the heading frame (x forward, z up)."""
    x = p.first + p.spacing * np.arange(p.bins)
    d = np.stack([x, np.zeros_like(x), -np.full_like(x, p.nominal_height)], axis=1)
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def cast(
    model: mujoco.MjModel, data: mujoco.MjData, origin: np.ndarray, directions: np.ndarray, exclude: int, cutoff: float
):
    """(distances (N,) [m], -1 where nothing is hit within cutoff) of unit rays (N, 3) world from origin (3,)."""
    n = len(directions)
    dist = np.empty(n)
    geom = np.empty(n, dtype=np.int32)
    mujoco.mj_multiRay(model, data, origin, directions.ravel(), None, 1, exclude, geom, dist, None, n, cutoff)
    return dist


class MountedRays:
    """Rays from a mount on a robot's base body: ``directions`` (N, 3) in the frame the subclass reads them in."""

    def __init__(self, params: DepthRaysParams | TerrainLidarParams, base_body: int, directions: np.ndarray) -> None:
        self.base_body, self.mount = base_body, np.asarray(params.mount, dtype=float)
        self.directions, self.size = directions, len(directions)

    def mount_pose(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """(base rotation (3, 3), the mount's world position (3,) [m])."""
        rot = data.xmat[self.base_body].reshape(3, 3)
        return rot, data.xpos[self.base_body] + rot @ self.mount


class DepthRays(MountedRays):
    """The depth image of robots from their MjData (one ``mj_multiRay`` per robot); directions in the base frame."""

    def __init__(self, params: DepthRaysParams, base_body: int) -> None:
        super().__init__(params, base_body, depth_directions(params))
        self.p = params

    def read(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        """(rows * cols,) float32 distance / far in [near / far, 1]."""
        p = self.p
        rot, origin = self.mount_pose(data)
        dist = cast(model, data, origin, self.directions @ rot.T, self.base_body, p.far)
        dist = np.where(dist < 0, p.far, np.clip(dist, p.near, p.far))
        return (dist / p.far).astype(np.float32)


class TerrainLidar(MountedRays):
    """The terrain lidar's heights of robots from their MjData (one ``mj_multiRay`` per robot); directions in the
    heading frame."""

    def __init__(self, params: TerrainLidarParams, base_body: int) -> None:
        super().__init__(params, base_body, lidar_directions(params))
        self.p = params

    def read(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        """(bins,) float32 terrain heights relative to the nominal ground under the scanner [m], clipped to +-1."""
        p = self.p
        rot, origin = self.mount_pose(data)
        yaw = math.atan2(rot[1, 0], rot[0, 0])
        c, s = math.cos(yaw), math.sin(yaw)
        heading = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        directions = self.directions @ heading.T
        dist = cast(model, data, origin, directions, self.base_body, p.range_max)
        z_hit = origin[2] + dist * directions[:, 2]
        height = z_hit - (origin[2] - p.nominal_height)
        return np.where(dist < 0, 0.0, np.clip(height, -1.0, 1.0)).astype(np.float32)
