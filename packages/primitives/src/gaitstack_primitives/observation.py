"""The policy observation, built the same way in training (a batch) and in the ``primitive``
controller (one robot): one function, so the two cannot drift apart.

Layout (B, D), in this order, with the scales applied:

==========================  =========  =======  ==================================================
block                       size       scale    meaning
==========================  =========  =======  ==================================================
``joint_pos``               n          1        q - q_default [rad]
``joint_vel``               n          0.05     qdot [rad/s]
``base_height``             1          1        base z above the terrain [m]
``gravity``                 3          1        world -z (gravity direction) in the body frame [-]
``base_lin_vel``            3          2        body-frame linear velocity [m/s]
``base_ang_vel``            3          0.25     body-frame angular velocity [rad/s]
``last_action``             n          1        a_{t-1}
``last_action2``            n          1        a_{t-2}
``command``                 3          2,2,0.25 (vx, vy, yaw rate)
``machine``                 U + 1      1        reward-machine state one-hot, dwell / min_dwell
``phase``                   2          1        sin, cos of the reference clip phase
==========================  =========  =======  ==================================================

The last two blocks exist only with a reward machine / a reference motion. With a height scan
(``env.height_scan``, privileged terrain information: what a teacher policy sees and a student does not)
one more block follows:

==========================  =========  =======  ==================================================
``height_scan``             P          1        clip(z_base - h(p_k), -1, 1) [m] at the scan's P points
                                                p_k, a grid about the base in its heading frame
==========================  =========  =======  ==================================================

The ``imitation`` layout (the humanoid method's observation, no linear velocity or height, which a
real humanoid does not measure directly):

==========================  =========  =======  ==================================================
``command``                 2          2, 0.25  (vx, yaw rate) as the policy sees it
``joint_pos``               n          1        q - q_default [rad]
``joint_vel``               n          0.05     qdot [rad/s]
``last_action``             n          1        a_{t-1}
``base_ang_vel``            3          0.25     body-frame angular velocity [rad/s]
``base_quat``               4          1        base orientation (w, x, y, z), w >= 0; in the heading
                                                frame (yaw removed) with ``env.base_quat_frame = "heading"``
``phase``                   2          1        sin, cos of the reference phase
==========================  =========  =======  ==================================================

Heading hold (``heading_gain`` k > 0): the yaw-rate slot of ``command`` carries the commanded rate
plus a heading correction, ``omega_obs = omega_d + clip(k * e_psi, -L, L)`` with
``e_psi = wrap(psi_d - psi)`` [rad] the error to the commanded heading (psi_d integrates omega_d)
and L = ``heading_rate_limit`` [rad/s] — the same law as legged_gym's heading commands. Without it
the ``yaw`` reward term penalises a heading the policy cannot observe (no absolute yaw in the
observation), so it cannot learn to correct drift. :func:`observed_command` is that law, used by
training and by the controller.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from gaitstack import wrap_angle

JOINT_VEL_SCALE, LIN_VEL_SCALE, ANG_VEL_SCALE = 0.05, 2.0, 0.25
COMMAND_SCALE = np.array([2.0, 2.0, 0.25])


@dataclass(frozen=True)
class ObservationSpec:
    n_joints: int
    machine_states: int = 0  # U, 0 without a machine
    phase: bool = False
    layout: str = "locomotion"  # or "imitation"
    action_dim: int = 0  # size of the action blocks; 0: one per joint
    extra: tuple[tuple[str, int], ...] = ()  # (name, size) blocks a subclass of the batch appends
    height_scan: int = 0  # points of the height scan, 0: none
    quat_frame: str = "world"  # imitation layout: base_quat in the world frame or the heading frame (yaw removed)

    @property
    def action_size(self) -> int:
        return self.action_dim or self.n_joints

    @property
    def blocks(self) -> dict[str, int]:
        n = self.n_joints
        if self.layout == "imitation":
            return {
                "command": 2,
                "joint_pos": n,
                "joint_vel": n,
                "last_action": self.action_size,
                "base_ang_vel": 3,
                "base_quat": 4,
                "phase": 2,
            }
        out = {
            "joint_pos": n,
            "joint_vel": n,
            "base_height": 1,
            "gravity": 3,
            "base_lin_vel": 3,
            "base_ang_vel": 3,
            "last_action": self.action_size,
            "last_action2": self.action_size,
            "command": 3,
        }
        if self.machine_states:
            out["machine"] = self.machine_states + 1
        if self.phase:
            out["phase"] = 2
        if self.height_scan:
            out["height_scan"] = self.height_scan
        for name, size in self.extra:
            out[name] = size
        return out

    @property
    def size(self) -> int:
        return sum(self.blocks.values())

    @classmethod
    def from_meta(cls, meta: dict, **extra) -> ObservationSpec:
        """The observation a primitive.json records (its ``observation`` and ``height_scan``); ``extra``: the fields
        a subclass's batch adds (``action_dim``, ``extra``)."""
        obs, scan = meta["observation"], scan_points_of(meta)
        return cls(
            obs["n_joints"],
            obs["machine_states"],
            obs["phase"],
            obs.get("layout", "locomotion"),
            height_scan=0 if scan is None else len(scan),
            quat_frame=obs.get("quat_frame", "world"),
            **extra,
        )

    def as_dict(self) -> dict:
        return {**asdict(self), "size": self.size, "blocks": self.blocks}


def observed_command(command: np.ndarray, yaw_error: np.ndarray, gain: float, limit: float) -> np.ndarray:
    """(B, 3) command as the policy sees it: (vx, vy, omega_d + clip(gain * yaw_error, +-limit)).
    command (B, 3) [m/s, m/s, rad/s]; yaw_error (B,) psi_d - psi [rad]; gain [1/s]; limit [rad/s]."""
    if gain == 0.0:
        return command
    out = np.array(command, dtype=float, copy=True)
    out[:, 2] += np.clip(gain * wrap_angle(yaw_error), -limit, limit)
    return out


def quat_to_rotation(quat: np.ndarray) -> np.ndarray:
    """(B, 4) unit quaternions (w, x, y, z), world<-body, to (B, 3, 3) rotation matrices."""
    w, x, y, z = quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3]
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def build_observation(
    spec: ObservationSpec,
    q: np.ndarray,
    q_default: np.ndarray,
    qd: np.ndarray,
    base_height: np.ndarray,
    rotation: np.ndarray,
    lin_vel_world: np.ndarray,
    ang_vel_body: np.ndarray,
    last_action: np.ndarray,
    last_action2: np.ndarray,
    command: np.ndarray,
    machine: np.ndarray | None = None,
    phase: np.ndarray | None = None,
    height_scan: np.ndarray | None = None,
) -> np.ndarray:
    """(B, spec.size - extras) float32 (the blocks a subclass appends are its own). Shapes: q, qd, actions
    (B, n); base_height (B,); rotation (B, 3, 3) world<-body; lin_vel_world (B, 3) [m/s]; ang_vel_body (B, 3)
    [rad/s]; command (B, 3); machine (B, U + 1); phase (B,) [rad]; height_scan (B, P) (:func:`height_scan`)."""
    rt = np.transpose(rotation, (0, 2, 1))
    gravity = -rt[:, :, 2]  # body-frame image of world -z
    lin_body = np.einsum("bij,bj->bi", rt, lin_vel_world)
    parts = [
        q - q_default,
        JOINT_VEL_SCALE * qd,
        base_height[:, None],
        gravity,
        LIN_VEL_SCALE * lin_body,
        ANG_VEL_SCALE * ang_vel_body,
        last_action,
        last_action2,
        command * COMMAND_SCALE,
    ]
    if spec.machine_states:
        parts.append(machine)
    if spec.phase:
        parts += [np.stack([np.sin(phase), np.cos(phase)], -1)]
    if spec.height_scan:
        if height_scan is None or height_scan.shape[1] != spec.height_scan:
            raise ValueError(f"the observation needs a height scan of {spec.height_scan} points")
        parts.append(height_scan)
    return np.concatenate(parts, axis=1).astype(np.float32)


def scan_points(x_range: tuple[float, float], y_range: tuple[float, float], spacing: float) -> np.ndarray:
    """(P, 2) scan points [m] in the heading frame (x forward, y left): a grid over x_range x y_range at
    ``spacing``, both ends included, x-major."""
    xs = np.arange(x_range[0], x_range[1] + 1e-9, spacing)
    ys = np.arange(y_range[0], y_range[1] + 1e-9, spacing)
    return np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)


def scan_points_of(meta: dict) -> np.ndarray | None:
    """(P, 2) the height-scan points a primitive was trained with (primitive.json ``height_scan``), or None."""
    scan = meta.get("height_scan")
    if not scan:
        return None
    return scan_points(tuple(scan["x_range"]), tuple(scan["y_range"]), float(scan["spacing"]))


def height_scan(world, base_pos: np.ndarray, yaw: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(B, P) ``clip(z_base - h(p), -1, 1)`` [m]: the base's height above the terrain at the scan points
    ``points`` (P, 2) of the heading frame (yaw (B,) [rad]) about base_pos (B, 3) [m]; ``world`` answers
    ``ground_heights(x, y)``."""
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    x = base_pos[:, :1] + c * points[None, :, 0] - s * points[None, :, 1]  # (B, P)
    y = base_pos[:, 1:2] + s * points[None, :, 0] + c * points[None, :, 1]
    h = world.ground_heights(x.ravel(), y.ravel()).reshape(x.shape)
    return np.clip(base_pos[:, 2:3] - h, -1.0, 1.0)


def remove_yaw(quat: np.ndarray) -> np.ndarray:
    """(B, 4) ``q_yaw(-psi) q`` of quaternions (B, 4) (w, x, y, z) with psi their ZYX yaw: the same tilt, heading 0."""
    w, x, y, z = quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3]
    psi = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    c, s = np.cos(psi / 2), np.sin(psi / 2)  # q_yaw(-psi) = (c, 0, 0, -s)
    return np.stack([c * w + s * z, c * x + s * y, c * y - s * x, c * z - s * w], axis=1)


def build_imitation_observation(
    q: np.ndarray,
    q_default: np.ndarray,
    qd: np.ndarray,
    ang_vel_body: np.ndarray,
    quat: np.ndarray,
    last_action: np.ndarray,
    command: np.ndarray,
    phase: np.ndarray,
    heading_frame: bool = False,
) -> np.ndarray:
    """(B, 3n + 11) float32 in the ``imitation`` layout. Shapes: q, qd, last_action (B, n);
    ang_vel_body (B, 3) [rad/s]; quat (B, 4) (w, x, y, z); command (B, 3) (vx, vy, yaw rate), of
    which vx and the yaw rate are observed; phase (B,) [rad]. ``heading_frame``: the quaternion with the
    base's yaw removed, ``q_yaw(-psi) q`` (roll and pitch only: a policy cannot learn to hold a world heading,
    which every training episode starting along the clip's direction otherwise teaches it)."""
    if heading_frame:
        quat = remove_yaw(quat)
    quat = quat * np.where(quat[:, :1] < 0, -1.0, 1.0)
    parts = [
        command[:, [0, 2]] * COMMAND_SCALE[[0, 2]],
        q - q_default,
        JOINT_VEL_SCALE * qd,
        last_action,
        ANG_VEL_SCALE * ang_vel_body,
        quat,
        np.stack([np.sin(phase), np.cos(phase)], -1),
    ]
    return np.concatenate(parts, axis=1).astype(np.float32)
