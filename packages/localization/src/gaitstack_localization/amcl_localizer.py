"""``amcl`` localiser: the AMCL filter (``amcl.AMCL``) on a ``lidar-2d`` scan and drifting odometry.

Every control tick ``update(state, sensors)`` integrates the odometry (``odometry.Odometry``, from the
base's own motion with drift); when the scanner (``sensor``, a ``lidar-2d`` id in the manifest's
``[[sensors]]``) has a new scan, the filter folds in the odometry step and the scan (after
``update_min_d`` / ``update_min_a`` of motion, as AMCL does). Beams are moved from the scanner's
mount into the base frame (the reading's ``mount``), so the filter estimates the base's pose.

``estimate()`` is the filter's last estimate carried forward by the odometry since that update
(AMCL's map -> odom correction applied to the newest odometry), so a follower acting on it moves
smoothly between filter updates.

Ground returns: a planar scanner on a trotting robot tilts by a degree or two, and from 0.4 m up a
beam pitched down 1 deg meets the floor 23 m away — a return a map of walls cannot explain. With
``ground_filter`` each beam's ray is tilted by the base's roll and pitch (the IMU's, from the robot
state) from the scanner's height (base height + ``mount_z``); a return within ``ground_margin`` of
where that ray meets the floor is dropped (laser_filters' ground removal, done on the scan plane).

Start: the robot's true start pose with ``initial_cov`` (a user's "2D pose estimate"), or
``initial_pose``, or with ``global_localization`` particles spread uniformly over the free cells.
A ``kidnap`` event moves every particle by ``offset`` (dx, dy [m], dyaw [rad], in the map frame)
at time ``t`` [s] without telling the filter: its belief is then as wrong as after the robot was
carried off, which is what recovery (``recovery_alpha_slow`` / ``recovery_alpha_fast``) must undo.

Recorded for the run folder: the estimate at every update and snapshots of the particle cloud
(``snapshot_every`` updates, at most ``snapshot_particles`` of them each).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gaitstack import GaitstackError, GridMap, RobotState
from pydantic import BaseModel, Field

from gaitstack_localization.amcl import AMCL, AMCLParams, LikelihoodField
from gaitstack_localization.odometry import Odometry, OdometryParams


class Kidnap(BaseModel):
    t: float = Field(..., ge=0, description="when [s]")
    offset: tuple[float, float, float] = Field(..., description="belief moved by (dx, dy [m], dyaw [rad])")


class AMCLLocalizerParams(AMCLParams):
    sensor: str = Field("lidar", description="id of the lidar-2d sensor in the manifest's [[sensors]]")
    odometry: OdometryParams = Field(default_factory=OdometryParams, description="odometry drift model")
    global_localization: bool = Field(False, description="start from particles spread over the whole map")
    kidnap: Kidnap | None = Field(None, description="move the belief away at one moment (recovery test)")
    ground_filter: bool = Field(True, description="drop returns where the tilted beam meets the floor")
    ground_margin: float = Field(0.1, ge=0, description="a return this share of the floor distance or nearer to it [-]")
    converged_spread: float = Field(
        0.3, gt=0, description="the filter counts as converged when its particles' position 1-sigma is below [m]"
    )
    snapshot_every: int = Field(10, ge=1, description="filter updates between particle-cloud snapshots")
    snapshot_particles: int = Field(300, ge=10, description="particles kept per snapshot")


def grid_field(grid: GridMap, max_dist: float) -> LikelihoodField:
    return LikelihoodField.from_occupancy(grid.occupied, grid.free, grid.resolution, grid.origin, max_dist)


class AMCLLocalizer:
    def __init__(self, params: AMCLLocalizerParams | None = None) -> None:
        self.p = params or AMCLLocalizerParams()

    def reset(self, context: Any, state: RobotState, grid_map: GridMap) -> None:
        p = self.p
        rng = context.rng("localizer") if context is not None else np.random.default_rng(p.seed)
        self.filter = AMCL(p)
        self.filter.rng = rng
        field = grid_field(grid_map, p.laser_likelihood_max_dist)
        true_pose = _pose_of(state)
        if p.global_localization:
            start = None
        else:
            start = tuple(p.initial_pose) if p.initial_pose is not None else tuple(true_pose)
        if start is None and not len(field.free):
            raise GaitstackError("the map has no free cell for global localisation", where="localizer.params")
        self.filter.reset(field, start)
        self.odometry = Odometry(p.odometry)
        self.odometry.reset(true_pose, state.t, rng)
        self._odom = self.odometry.pose.copy()
        self._at_update = (self.filter.estimate(), self._odom.copy())
        self._last_scan_t = -math.inf
        self._kidnapped = False
        self.updates: list[dict[str, Any]] = []
        self.snapshots: list[dict[str, Any]] = []
        self._snapshot(state.t)

    def update(self, state: RobotState, sensors: dict[str, dict[str, np.ndarray]]) -> None:
        p = self.p
        self._odom = self.odometry.update(_pose_of(state), state.t, state)
        if p.kidnap is not None and not self._kidnapped and state.t >= p.kidnap.t:
            self._kidnapped = True
            self._move_belief(np.asarray(p.kidnap.offset, float))
        reading = sensors.get(p.sensor)
        if reading is None:
            raise GaitstackError(
                f"no reading from sensor '{p.sensor}'",
                where="localizer.params.sensor",
                choices=list(sensors),
                fix="Add a lidar-2d under [[sensors]] with that id",
            )
        t = float(reading["t"])
        if t <= self._last_scan_t:
            return
        self._last_scan_t = t
        ranges = np.asarray(reading["ranges"], np.float64)
        if p.ground_filter:
            ranges = drop_ground_returns(reading, state, p.ground_margin)
        ranges, angles = base_frame_beams({**reading, "ranges": ranges})
        if self.filter.update(self._odom, ranges, angles, float(reading.get("range_max", 30.0))):
            estimate = self.filter.estimate()
            self._at_update = (estimate, self._odom.copy())
            self.updates.append(
                {"t": state.t, "estimate": estimate, "truth": _pose_of(state), "particles": len(self.filter.particles)}
            )
            if len(self.updates) % p.snapshot_every == 0:
                self._snapshot(state.t)

    def estimate(self) -> np.ndarray:
        """(x, y, yaw): the last filter estimate moved by the odometry since (see the module)."""
        (ex, ey, eyaw), odom_then = self._at_update
        dx, dy = self._odom[0] - odom_then[0], self._odom[1] - odom_then[1]
        c, s = math.cos(odom_then[2]), math.sin(odom_then[2])
        lx, ly = c * dx + s * dy, -s * dx + c * dy  # the step in the odometry's heading frame
        c, s = math.cos(eyaw), math.sin(eyaw)
        return np.array(
            [
                ex + c * lx - s * ly,
                ey + s * lx + c * ly,
                math.remainder(eyaw + self._odom[2] - odom_then[2], 2 * math.pi),
            ]
        )

    def spread(self) -> float:
        """1-sigma of the particles' positions [m] (sqrt of the covariance trace)."""
        w = self.filter.weights / self.filter.weights.sum()
        xy = self.filter.particles[:, :2]
        mean = w @ xy
        return float(math.sqrt(w @ ((xy - mean) ** 2).sum(axis=1)))

    def converged(self) -> bool:
        return self.spread() < self.p.converged_spread

    def _move_belief(self, offset: np.ndarray) -> None:
        f = self.filter
        f.particles[:, :2] += offset[:2]
        f.particles[:, 2] = np.remainder(f.particles[:, 2] + offset[2] + np.pi, 2 * np.pi) - np.pi
        estimate = f.estimate()
        self._at_update = (estimate, self._odom.copy())

    def _snapshot(self, t: float) -> None:
        particles = self.filter.particles
        keep = self.filter.rng.choice(len(particles), min(len(particles), self.p.snapshot_particles), replace=False)
        self.snapshots.append({"t": t, "particles": particles[keep].copy()})

    def metrics(self) -> dict[str, Any]:
        counts = [u["particles"] for u in self.updates]
        return {
            "filter_updates": len(self.updates),
            "particles_min": min(counts) if counts else None,
            "particles_max": max(counts) if counts else None,
            "kidnapped_at_s": self.p.kidnap.t if self.p.kidnap is not None and self._kidnapped else None,
            "odometry": self.p.odometry.source,
            "odometry_blind_share": (
                self.odometry.blind_steps / max(self.odometry.blind_steps + self.odometry.stance_steps, 1)
                if self.p.odometry.source == "legs"
                else None
            ),  # leg odometry: share of ticks with no foot in stance at both ends
        }


def drop_ground_returns(reading: dict[str, np.ndarray], state: RobotState, margin: float) -> np.ndarray:
    """The scan's ranges with returns from the floor set to ``inf``: beam k's unit direction in the
    scanner's plane, rotated by the base's roll and pitch, descends at ``-dz`` per metre from the
    scanner's height h (base height + ``mount_z``) and meets the floor at ``h / -dz``; a return within
    ``margin`` of that distance is the floor's."""
    ranges = np.asarray(reading["ranges"], np.float64).copy()
    angles = np.asarray(reading["angles"], np.float64)
    roll, pitch = float(state.rpy[0]), float(state.rpy[1])
    height = float(state.base_pos[2]) + float(reading.get("mount_z", 0.0))
    myaw = float(reading.get("mount", (0.0, 0.0, 0.0))[2])
    a = angles + myaw
    # world-frame z of the body-frame unit vector (cos a, sin a, 0) under R = Rz(yaw) Ry(pitch) Rx(roll)
    dz = -np.sin(pitch) * np.cos(a) + np.cos(pitch) * np.sin(roll) * np.sin(a)
    with np.errstate(divide="ignore"):
        floor = np.where(dz < -1e-6, height / -dz, np.inf)
    ranges[np.isfinite(ranges) & (ranges >= (1.0 - margin) * floor)] = np.inf
    return ranges


def base_frame_beams(reading: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(ranges, angles) of a scan's end points seen from the base (the reading's ``mount`` applied)."""
    ranges = np.asarray(reading["ranges"], np.float64)
    angles = np.asarray(reading["angles"], np.float64)
    mx, my, myaw = (float(v) for v in reading.get("mount", (0.0, 0.0, 0.0)))
    if mx == 0.0 and my == 0.0 and myaw == 0.0:
        return ranges, angles
    valid = np.isfinite(ranges)
    r = np.where(valid, ranges, 0.0)
    x = mx + r * np.cos(angles + myaw)
    y = my + r * np.sin(angles + myaw)
    return np.where(valid, np.hypot(x, y), np.inf), np.arctan2(y, x)


def _pose_of(state: RobotState) -> np.ndarray:
    return np.array([state.base_pos[0], state.base_pos[1], state.rpy[2]])
