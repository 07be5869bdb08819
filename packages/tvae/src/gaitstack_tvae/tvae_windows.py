"""Training samples of the TVAE from a lifted data set: 3-frame proprioceptive windows and their torques.

A sample is frame k of a trajectory (k >= 3: the first frames hold the initial-noise transient, where
11 % of trot plans exceed the motors' torques; shared/notes/tvae.md) with frames k - 2 .. k as its window
and the planned torques of frame k as its target. Whole trajectories go to validation (every
``1 / validation_share``-th by a seeded permutation), so no window is shared across the split.

Normalisation (``Normaliser``, stored as npz + JSON beside the model): inputs and torques per channel by
the training set's mean and standard deviation; channels the 2D data never excites (std < 1e-6: roll,
yaw, sideways) are *masked*, set to 0 after normalising, so that the encoder ignores them on the 3D
robot too (unmasked, the decoder in closed loop was 3.5 N m off).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

FRAMES = 3
FIRST_FRAME = 3


@dataclass(frozen=True)
class Normaliser:
    input_mean: np.ndarray  # (23,)
    input_std: np.ndarray  # (23,)
    mask: np.ndarray  # (23,) 1 excited, 0 masked
    torque_mean: np.ndarray  # (12,)
    torque_std: np.ndarray  # (12,)
    gaits: tuple[str, ...]

    def inputs(self, windows: np.ndarray) -> np.ndarray:
        return ((windows - self.input_mean) / self.input_std * self.mask).astype(np.float32)

    def torques(self, tau: np.ndarray) -> np.ndarray:
        return ((tau - self.torque_mean) / self.torque_std).astype(np.float32)

    def save(self, stem: Path) -> None:
        np.savez(
            stem.with_suffix(".npz"),
            input_mean=self.input_mean,
            input_std=self.input_std,
            mask=self.mask,
            torque_mean=self.torque_mean,
            torque_std=self.torque_std,
        )
        stem.with_suffix(".json").write_text(json.dumps({"gaits": list(self.gaits), "frames": FRAMES}, indent=1))

    @classmethod
    def load(cls, stem: Path) -> Normaliser:
        with np.load(stem.with_suffix(".npz")) as z:
            arrays = {k: z[k] for k in z.files}
        meta = json.loads(stem.with_suffix(".json").read_text())
        return cls(**arrays, gaits=tuple(meta["gaits"]))


@dataclass(frozen=True)
class WindowSet:
    windows: np.ndarray  # (S, 3, 23) raw
    torques: np.ndarray  # (S, 12) [N m]
    gait: np.ndarray  # (S,) int64
    trajectory: np.ndarray  # (S,) which trajectory


def windows_of(data: dict[str, np.ndarray], trajectories: np.ndarray, target: str = "tau_policy") -> WindowSet:
    proprio, tau = data["proprio"][trajectories], data[target][trajectories]  # (T, H, 23), (T, H, 12)
    horizon = proprio.shape[1]
    frames = np.arange(FIRST_FRAME, horizon)
    index = frames[:, None] + np.arange(-FRAMES + 1, 1)[None, :]  # (F, 3)
    windows = proprio[:, index]  # (T, F, 3, 23)
    count = len(trajectories) * len(frames)
    return WindowSet(
        windows.reshape(count, FRAMES, -1),
        tau[:, frames].reshape(count, -1),
        np.repeat(data["gait"][trajectories].astype(np.int64), len(frames)),
        np.repeat(trajectories, len(frames)),
    )


def split(n_trajectories: int, validation_share: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    order = np.random.default_rng(seed).permutation(n_trajectories)
    n_val = max(1, int(round(validation_share * n_trajectories)))
    return np.sort(order[n_val:]), np.sort(order[:n_val])


def fit_normaliser(train: WindowSet, gaits: tuple[str, ...]) -> Normaliser:
    flat = train.windows.reshape(-1, train.windows.shape[-1])
    std = flat.std(axis=0)
    mask = (std > 1e-6).astype(np.float64)
    return Normaliser(
        flat.mean(axis=0),
        np.where(std > 1e-6, std, 1.0),
        mask,
        train.torques.mean(axis=0),
        np.maximum(train.torques.std(axis=0), 1e-3),
        gaits,
    )
