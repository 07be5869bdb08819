"""The camera as perception knows it: pinhole intrinsics and the nominal mount in the heading frame.

Heading frame: origin on the ground under the robot, x forward (the robot's heading), y left, z up.
The camera sits at ``height`` [m] above that origin (``forward`` [m] ahead of it), pitched down by
``pitch_deg``. Pixel (u, v) with depth d (z along the optical axis) back-projects to camera-frame
``(x_c, y_c, z_c) = ((u - cx) d / fx, -(v - cy) d / fy, -d)`` (MuJoCo/OpenGL axes: +x right, +y up,
looking along -z), then to the heading frame by the mount rotation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CameraModel:
    width: int
    height_px: int
    fov_y_deg: float
    height: float  # [m] above the ground
    pitch_deg: float  # downward
    forward: float = 0.0  # [m] ahead of the heading frame's origin

    @classmethod
    def from_reading(cls, reading: dict) -> CameraModel:
        """The nominal camera of an ``rgbd-camera`` reading (its image size and the mount it carries)."""
        h, w = reading["depth"].shape
        return cls(w, h, float(reading["fov_y_deg"]), float(reading["camera_height"]), float(reading["pitch_deg"]))

    @property
    def fy(self) -> float:
        return 0.5 * self.height_px / math.tan(math.radians(self.fov_y_deg) / 2)

    @property
    def cx(self) -> float:
        return (self.width - 1) / 2

    @property
    def cy(self) -> float:
        return (self.height_px - 1) / 2

    def rotation(self) -> np.ndarray:
        """(3, 3) camera axes in the heading frame (columns: camera x right, y up, z backward)."""
        p = math.radians(self.pitch_deg)
        forward = np.array([math.cos(p), 0.0, -math.sin(p)])  # the optical axis (-z_cam)
        right = np.array([0.0, -1.0, 0.0])
        up = np.cross(right, forward)
        return np.column_stack([right, up, -forward])

    def back_project(self, depth: np.ndarray) -> np.ndarray:
        """(H, W, 3) heading-frame points [m] of a depth image (H, W) [m]; NaN where depth is not
        finite and positive (dropout, sky)."""
        h, w = depth.shape
        u = np.arange(w, dtype=np.float32)[None, :]
        v = np.arange(h, dtype=np.float32)[:, None]
        d = np.where(np.isfinite(depth) & (depth > 0), depth, np.nan).astype(np.float32)
        xc = (u - self.cx) * d / self.fy
        yc = -(v - self.cy) * d / self.fy
        zc = -d
        r = self.rotation().astype(np.float32)
        points = np.stack([xc, yc, zc], axis=-1) @ r.T
        points[..., 0] += self.forward
        points[..., 2] += self.height
        return points


def upward_facing(points: np.ndarray, max_tilt_deg: float = 35.0, unknown: bool = False) -> np.ndarray:
    """(H, W) bool: pixels whose surface faces up (normal within ``max_tilt_deg`` of vertical), from
    the cross product of the points' (H, W, 3) [m] image-axis differences. On a clean render this tells
    a stair's tread from its riser. ``unknown``: what a pixel without a normal (NaN) counts as."""
    dv, du = np.gradient(points, axis=(0, 1))
    normal = np.cross(du, dv)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.abs(normal[..., 2]) / np.linalg.norm(normal, axis=-1)
    return np.nan_to_num(cos, nan=1.0 if unknown else 0.0) > math.cos(math.radians(max_tilt_deg))
