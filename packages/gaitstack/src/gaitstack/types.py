"""Core types that components exchange. Components talk only through these.

Frames: ``world`` is the MuJoCo world frame (z up); ``body`` is the robot's base frame.
Quaternions are (w, x, y, z), MuJoCo's order.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class VelocityCommand:
    """A base velocity command in the heading frame (yaw-aligned, z up).

    Attributes
    ----------
    vx: forward velocity [m/s]
    vy: lateral velocity, positive to the left [m/s]
    yaw_rate: turn rate about world z [rad/s]
    """

    vx: float = 0.0
    vy: float = 0.0
    yaw_rate: float = 0.0

    COMPONENTS = ("vx", "vy", "yaw_rate")

    def as_array(self) -> np.ndarray:
        return np.array([self.vx, self.vy, self.yaw_rate])  # (3,)

    @classmethod
    def from_array(cls, values: np.ndarray) -> VelocityCommand:
        return cls(float(values[0]), float(values[1]), float(values[2]))


@dataclass(frozen=True)
class RobotState:
    """The robot as sensed at one control tick.

    Attributes
    ----------
    t: simulation time [s]
    base_pos: base position in world (3,) [m]
    base_quat: base orientation world<-body, (w, x, y, z) (4,)
    base_lin_vel: base linear velocity in world (3,) [m/s]
    base_ang_vel: base angular velocity in body frame (3,) [rad/s]
    q: joint positions in robot.toml joint order (n,) [rad or m]
    qd: joint velocities (n,) [rad/s or m/s]
    tau: actuator torques applied at the last physics step (n,) [N m]
    foot_pos: foot site positions in world (n_feet, 3) [m]
    foot_contact: foot touching anything (n_feet,) bool
    terrain_contact: any robot geom touching terrain feature i, in manifest order (n_terrain,) bool

    In the run loop the arrays are views of a preallocated row (:mod:`gaitstack.sim.state_reader`):
    valid through the next tick, overwritten on the one after; copy what you keep longer.
    """

    t: float
    base_pos: np.ndarray
    base_quat: np.ndarray
    base_lin_vel: np.ndarray
    base_ang_vel: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    foot_pos: np.ndarray
    foot_contact: np.ndarray
    terrain_contact: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))

    @property
    def rotation(self) -> np.ndarray:
        """World<-body rotation matrix (3, 3)."""
        return quat_to_matrix(self.base_quat)

    @property
    def rpy(self) -> np.ndarray:
        """Roll, pitch, yaw (ZYX Euler) [rad] (3,)."""
        return quat_to_rpy(self.base_quat)

    @property
    def heading_velocity(self) -> np.ndarray:
        """Base linear velocity in the yaw-aligned heading frame (3,) [m/s]."""
        yaw = self.rpy[2]
        c, s = np.cos(yaw), np.sin(yaw)
        v = self.base_lin_vel
        return np.array([c * v[0] + s * v[1], -s * v[0] + c * v[1], v[2]])

    @property
    def yaw_rate(self) -> float:
        """Angular velocity about world z [rad/s]."""
        return float((self.rotation @ self.base_ang_vel)[2])


@dataclass(frozen=True)
class JointCommand:
    """Joint-level command, applied at physics rate as

    ``tau = clip(kp * (q - q_meas) + kd * (qd - qd_meas) + tau_ff, -tau_max, tau_max)``

    All arrays are (n,) in robot.toml joint order: ``q`` [rad], ``qd`` [rad/s], ``kp`` [N m/rad],
    ``kd`` [N m s/rad], ``tau_ff`` [N m]. ``kp = kd = 0`` gives pure torque control.
    """

    q: np.ndarray
    qd: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    tau_ff: np.ndarray

    @classmethod
    def position(cls, q: np.ndarray, kp: np.ndarray, kd: np.ndarray) -> JointCommand:
        n = len(q)
        return cls(np.asarray(q, float), np.zeros(n), np.asarray(kp, float), np.asarray(kd, float), np.zeros(n))

    @classmethod
    def torque(cls, tau: np.ndarray) -> JointCommand:
        n = len(tau)
        zeros = np.zeros(n)
        return cls(zeros, zeros, zeros, zeros, np.asarray(tau, float))


@dataclass(frozen=True)
class TerrainEstimate:
    """What perception believes about the terrain ahead.

    Attributes
    ----------
    label: terrain class ("flat", "slope", "stairs", "narrow-passage", ...)
    confidence: probability of ``label`` in [0, 1]
    slope: inclination ahead [rad]
    step_height: stair riser height [m], 0 when none
    clearance: free height above ground [m], inf when open
    boundary_distance: horizontal distance from the robot to where the terrain ahead changes [m],
        inf when it does not (flat ground)
    passable_mask: (H, W) bool, the image pixels the robot can walk on (None without an image)
    passable_points: (k, 3) those pixels' ground points in the robot's heading frame [m]
    instances: per-object masks (backends with object classes)
    """

    label: str = "flat"
    confidence: float = 1.0
    slope: float = 0.0
    step_height: float = 0.0
    clearance: float = float("inf")
    boundary_distance: float = float("inf")
    passable_mask: np.ndarray | None = None
    passable_points: np.ndarray | None = None
    instances: tuple[InstanceMask, ...] = ()


@dataclass(frozen=True)
class GridMap:
    """A 2D occupancy map for localisation: which cells are walls and which are known free.

    Attributes
    ----------
    occupied: (rows, cols) bool, row 0 at the smallest y (``nav_msgs/OccupancyGrid``'s order)
    free: (rows, cols) bool, cells known to be free (neither occupied nor unknown)
    resolution: cell side [m]
    origin: world (x, y) of the lower-left corner of cell (0, 0) [m] (axis-aligned maps)
    """

    occupied: np.ndarray
    free: np.ndarray
    resolution: float
    origin: tuple[float, float]


@dataclass(frozen=True)
class InstanceMask:
    """One object a perceptor found in an image: its class, score and pixel mask (H, W) bool."""

    label: str
    score: float
    mask: np.ndarray


@dataclass(frozen=True)
class Path:
    """A planar path of waypoints in world coordinates.

    Attributes
    ----------
    points: waypoints (k, 2) [m]
    frame: frame name, "world" by default
    """

    points: np.ndarray
    frame: str = "world"
    meta: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2:
            raise ValueError(f"Path.points must have shape (k, 2), got {pts.shape}")
        object.__setattr__(self, "points", pts)

    @property
    def length(self) -> float:
        """Total length [m]."""
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=1).sum())

    @classmethod
    def from_list(cls, points: list[list[float]] | list[tuple[float, float]]) -> Path:
        return cls(np.asarray(points, dtype=float))


def quat_to_matrix(quat: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) of a unit quaternion (w, x, y, z)."""
    w, x, y, z = quat
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def wrap_angle(angle: np.ndarray | float) -> np.ndarray:
    """Angles [rad] wrapped to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def quat_to_rpy(quat: np.ndarray) -> np.ndarray:
    """ZYX Euler angles (roll, pitch, yaw) [rad] of quaternions (..., 4) in (w, x, y, z)."""
    q = np.asarray(quat, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=-1)
