"""The motion-clip type every loader produces: a skeleton and its motion, in metres, Z up.

World frame: x forward, y left, z up. ``local_rot`` holds each joint's rotation relative to its
parent as quaternions (w, x, y, z); the root's world pose is ``root_pos`` / ``root_rot``. Forward
kinematics::

    R_j = R_parent(j) r_j,        p_j = p_parent(j) + R_parent(j) offset_j

with ``R_root = root_rot`` and ``p_root = root_pos``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
from gaitstack import GaitstackError
from scipy.spatial.transform import Rotation


def wxyz_to_rotation(q: np.ndarray) -> Rotation:
    q = np.asarray(q, dtype=float)
    return Rotation.from_quat(np.concatenate([q[..., 1:], q[..., :1]], axis=-1).reshape(-1, 4))


def rotation_to_wxyz(r: Rotation, shape: tuple[int, ...]) -> np.ndarray:
    xyzw = r.as_quat().reshape(*shape, 4)
    return np.concatenate([xyzw[..., 3:], xyzw[..., :3]], axis=-1)


@dataclass(frozen=True)
class Skeleton:
    names: tuple[str, ...]
    parents: tuple[int, ...]  # -1 for the root; parents come before children
    offsets: np.ndarray  # (J, 3) [m] from the parent joint, in the parent's frame at zero pose

    def index(self, name: str, where: str = "skeleton") -> int:
        if name not in self.names:
            raise GaitstackError(f"unknown source joint '{name}'", where=where, choices=self.names, got=name)
        return self.names.index(name)

    def rest_positions(self) -> np.ndarray:
        """(J, 3) joint positions [m] at the zero pose (every rotation identity), the root at the origin."""
        out = np.zeros((len(self.names), 3))
        for k, parent in enumerate(self.parents):
            if parent >= 0:
                out[k] = out[parent] + self.offsets[k]
        return out


@dataclass(frozen=True)
class MotionClip:
    fps: float
    skeleton: Skeleton
    root_pos: np.ndarray  # (T, 3) [m]
    root_rot: np.ndarray  # (T, 4) (w, x, y, z)
    local_rot: np.ndarray  # (T, J, 4) (w, x, y, z); the root's entry is identity
    source: str = ""
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for name in ("root_pos", "root_rot", "local_rot"):
            value = getattr(self, name)
            if not np.all(np.isfinite(value)):
                bad = np.argwhere(~np.isfinite(value))[0]
                raise GaitstackError(
                    f"{name} holds NaN or inf (first at frame {bad[0]})",
                    where=self.source or "clip",
                    fix="Clean the file or crop the bad frames",
                )
        t = len(self.root_pos)
        if self.root_rot.shape != (t, 4) or self.local_rot.shape != (t, len(self.skeleton.names), 4):
            raise GaitstackError(
                f"inconsistent clip arrays: root_pos {self.root_pos.shape}, root_rot "
                f"{self.root_rot.shape}, local_rot {self.local_rot.shape}",
                where=self.source or "clip",
            )

    @property
    def n_frames(self) -> int:
        return len(self.root_pos)

    @property
    def duration(self) -> float:
        return self.n_frames / self.fps

    @cached_property
    def world_rotations(self) -> tuple[Rotation, ...]:
        """Each joint's world rotation R_j, (T,) rotations per joint, by forward kinematics."""
        world: list[Rotation] = []
        for k, parent in enumerate(self.skeleton.parents):
            local = wxyz_to_rotation(self.local_rot[:, k])
            world.append((wxyz_to_rotation(self.root_rot) if parent < 0 else world[parent]) * local)
        return tuple(world)

    @cached_property
    def keypoints(self) -> np.ndarray:
        """World joint positions (T, J, 3) [m] by forward kinematics."""
        t, j = self.n_frames, len(self.skeleton.names)
        out = np.zeros((t, j, 3))
        world = self.world_rotations
        for k, parent in enumerate(self.skeleton.parents):
            if parent < 0:
                out[:, k] = self.root_pos
            else:
                out[:, k] = out[:, parent] + world[parent].apply(self.skeleton.offsets[k])
        return out

    def resample(self, fps: float) -> MotionClip:
        """The clip at ``fps`` frames/s over the same time span: positions interpolated linearly,
        rotations by slerp (every joint's local rotation and the root's)."""
        from scipy.spatial.transform import Slerp

        if not (np.isfinite(fps) and fps > 0):
            raise GaitstackError(f"the frame rate must be positive, got {fps}", where="resample", fix="Pass --fps > 0")
        t_old = np.arange(self.n_frames) / self.fps
        n = int(np.floor(t_old[-1] * fps + 1e-9)) + 1
        if n < 2:
            raise GaitstackError(f"{fps} frames/s leaves fewer than 2 frames of the clip", where="resample")
        t_new = np.arange(n) / fps
        root_pos = np.column_stack([np.interp(t_new, t_old, self.root_pos[:, a]) for a in range(3)])

        def slerp(q: np.ndarray) -> np.ndarray:
            return rotation_to_wxyz(Slerp(t_old, wxyz_to_rotation(q))(t_new), (n,))

        local = np.stack([slerp(self.local_rot[:, k]) for k in range(len(self.skeleton.names))], axis=1)
        return replace(
            self,
            fps=float(fps),
            root_pos=root_pos,
            root_rot=slerp(self.root_rot),
            local_rot=local,
            notes=self.notes + (f"resampled from {self.fps:g} to {fps:g} frames/s",),
        )

    def crop(self, start: int, end: int) -> MotionClip:
        """Frames [start, end)."""
        if not 0 <= start < end <= self.n_frames:
            raise GaitstackError(f"crop [{start}, {end}) outside the clip's {self.n_frames} frames", where="crop")
        return replace(
            self,
            root_pos=self.root_pos[start:end],
            root_rot=self.root_rot[start:end],
            local_rot=self.local_rot[start:end],
            notes=self.notes + (f"cropped to [{start}, {end})",),
        )
