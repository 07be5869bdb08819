"""Clip cleaning: time-window cropping and 3-sigma outlier correction.

Channels: the root position (3) and each joint's local rotation as a rotation vector (3 per joint),
(T, C) in all. Two rules, named in the output:

``values``
    the rule as usually stated: a sample is an outlier when ``|x_t - mean(x)| > 3 std(x)`` over the
    clip, per channel.
``deviation``
    on the deviation from the neighbours, ``d_t = x_t - (x_{t-1} + x_{t+1}) / 2``: an outlier when
    ``|d_t| > max(3 sigma_d, min_threshold)``, with ``sigma_d`` a robust (median absolute deviation)
    spread, and ``|d_t|`` a local peak (a spike's neighbours deviate by half of it). A spike is large against its neighbours even when it is small against the clip's range,
    which is why this finds injected spikes far more reliably.

An outlier sample is replaced by the average of its neighbouring frames (at the two ends, by the
line through the next two frames).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
from gaitstack import GaitstackError
from scipy.spatial.transform import Rotation

from gaitstack_retarget.motion_clip import MotionClip, rotation_to_wxyz, wxyz_to_rotation

Mode = Literal["values", "deviation"]


def clip_channels(clip: MotionClip) -> np.ndarray:
    """(T, 3 + 3 J): root position, then each joint's rotation vector."""
    t, j = clip.n_frames, len(clip.skeleton.names)
    rotvec = wxyz_to_rotation(clip.local_rot.reshape(-1, 4)).as_rotvec().reshape(t, j * 3)
    return np.concatenate([clip.root_pos, rotvec], axis=1)


def with_channels(clip: MotionClip, channels: np.ndarray) -> MotionClip:
    t, j = clip.n_frames, len(clip.skeleton.names)
    local = rotation_to_wxyz(Rotation.from_rotvec(channels[:, 3:].reshape(-1, 3)), (t, j))
    return replace(clip, root_pos=channels[:, :3].copy(), local_rot=local)


def _neighbour_mean(x: np.ndarray) -> np.ndarray:
    """(x_{t-1} + x_{t+1}) / 2 inside; at the two ends the line through the next two frames."""
    out = np.empty_like(x)
    out[1:-1] = (x[:-2] + x[2:]) / 2
    out[0] = 2 * x[1] - x[2] if len(x) > 2 else x[1]
    out[-1] = 2 * x[-2] - x[-3] if len(x) > 2 else x[-2]
    return out


def detect_outliers(x: np.ndarray, mode: Mode = "deviation", min_threshold: float = 0.3) -> np.ndarray:
    """(T, C) bool outlier samples of channels x (T, C)."""
    if len(x) < 3:
        return np.zeros(x.shape, dtype=bool)
    if mode == "values":
        mean, std = x.mean(axis=0), x.std(axis=0)
        return np.abs(x - mean) > 3 * np.where(std > 0, std, np.inf)
    if mode == "deviation":
        d = np.abs(x - _neighbour_mean(x))
        sigma = 1.4826 * np.median(np.abs(d - np.median(d, axis=0)), axis=0)  # MAD -> std for Gaussian data
        flags = d > np.maximum(3 * sigma, min_threshold)
        # a spike also lifts its two neighbours' deviation to half its own: keep only the local peak
        prev = np.vstack([np.zeros((1, d.shape[1])), d[:-1]])
        nxt = np.vstack([d[1:], np.zeros((1, d.shape[1]))])
        return flags & (d >= prev) & (d >= nxt)
    raise GaitstackError(f"unknown outlier mode '{mode}'", where="outliers", choices=("values", "deviation"), got=mode)


def correct_outliers(x: np.ndarray, flags: np.ndarray) -> np.ndarray:
    out = x.copy()
    out[flags] = _neighbour_mean(x)[flags]
    return out


@dataclass(frozen=True)
class CleaningReport:
    mode: str
    flagged: int
    flagged_frames: int


def clean_clip(
    clip: MotionClip, mode: Mode = "deviation", min_threshold: float = 0.3
) -> tuple[MotionClip, CleaningReport]:
    x = clip_channels(clip)
    flags = detect_outliers(x, mode, min_threshold)
    cleaned = with_channels(clip, correct_outliers(x, flags))
    report = CleaningReport(mode, int(flags.sum()), int(flags.any(axis=1).sum()))
    note = f"outliers: {report.flagged} samples corrected ({mode} rule)"
    return replace(cleaned, notes=clip.notes + (note,)), report


def inject_spikes(
    clip: MotionClip, rng: np.random.Generator, count: int = 10, magnitude: float = 0.6
) -> tuple[MotionClip, np.ndarray]:
    """Add ``count`` spikes of +-``magnitude`` [rad] to random rotation channels of random interior
    frames; returns the clip and the (T, C) bool mask of the spiked samples."""
    x = clip_channels(clip)
    mask = np.zeros(x.shape, dtype=bool)
    rot_channels = np.arange(3 + 3, x.shape[1])  # skip the root position and the root's own rotation
    while mask.sum() < count:
        t, c = rng.integers(1, len(x) - 1), rng.choice(rot_channels)
        if mask[max(t - 1, 0) : t + 2, c].any():
            continue
        mask[t, c] = True
        x[t, c] += magnitude * rng.choice([-1.0, 1.0])
    return with_channels(clip, x), mask


def stationary_crop(clip: MotionClip, speed: float = 0.05, rate: float = 0.2) -> tuple[int, int]:
    """[start, end) without the stationary frames at either end: root slower than ``speed`` [m/s] and
    every joint slower than ``rate`` [rad/s]."""
    x = clip_channels(clip)
    vel = np.abs(np.diff(x, axis=0)) * clip.fps  # (T-1, C)
    moving = (np.linalg.norm(vel[:, :3], axis=1) > speed) | (vel[:, 3:].max(axis=1) > rate)
    idx = np.flatnonzero(moving)
    if not len(idx):
        return 0, clip.n_frames
    return int(idx[0]), int(idx[-1] + 2)
