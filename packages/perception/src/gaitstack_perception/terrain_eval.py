"""Held-out evaluation of a terrain perceptor: class accuracy, passable-region IoU, boundary error.

Frames come from scenes of seeds never used for training data (``HELD_OUT_SEED`` on), each scene
seen from ``frames_per_scene`` camera poses drawn as a walking robot would hold its head (eye
1.2-1.5 m, pitch 22-35 deg down, yaw within 8 deg, 0-0.5 m lateral offset, standing 0.5 m behind to
0.3 m ahead of the scene origin). Noise follows the camera's profiles (``gaitstack.NOISE_PROFILES``):
depth noise and dropout on the rendered depth, and the mount tilt as a pitch / roll error of the
rendered pose that the perceptor is not told about.

Passable IoU compares the predicted passable pixels with the true ones (walkable classes on upward
surfaces) inside the perceptor's map footprint (``range_x`` ahead, ``half_width`` to each side), where
it reports anything at all.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
from gaitstack import NOISE_PROFILES, noisy_depth

from gaitstack_perception.camera_model import CameraModel
from gaitstack_perception.scene_classes import TERRAIN_CLASSES
from gaitstack_perception.scene_render import CameraPose, LabelledFrame, SceneRenderer
from gaitstack_perception.warehouse_scene import SceneTruth, build_scene

TRAIN_SEEDS = range(0, 1_000_000)
HELD_OUT_SEED = 1_000_000
"""Scenes for training use seeds below this; evaluation scenes start here."""


@dataclass(frozen=True)
class EvalFrame:
    frame: LabelledFrame
    truth: SceneTruth
    camera: CameraModel  # the nominal camera (what the perceptor is told)
    depth: np.ndarray  # the depth the perceptor sees (noise applied)


def draw_pose(rng: np.random.Generator, tilt_deg: float = 0.0) -> tuple[CameraPose, CameraPose]:
    """(nominal pose, rendered pose): the rendered one carries the mount tilt error."""
    nominal = CameraPose(
        x=float(rng.uniform(-0.5, 0.3)),
        y=float(rng.uniform(-0.25, 0.25)),
        yaw_deg=float(rng.uniform(-8, 8)),
        height=float(rng.uniform(1.2, 1.5)),
        pitch_deg=float(rng.uniform(22, 35)),
    )
    pitch_error, roll_error = rng.uniform(-tilt_deg, tilt_deg, size=2) if tilt_deg > 0 else (0.0, 0.0)
    rendered = CameraPose(
        nominal.x,
        nominal.y,
        nominal.yaw_deg,
        nominal.height,
        nominal.pitch_deg + float(pitch_error),
        float(roll_error),
    )
    return nominal, rendered


def scene_frames(
    n_scenes: int, *, noise: str = "none", frames_per_scene: int = 2, seed: int = HELD_OUT_SEED, size=(160, 120)
) -> Iterator[EvalFrame]:
    """Frames of scenes ``seed .. seed + n_scenes - 1``, terrain classes in turn (balanced)."""
    profile = NOISE_PROFILES[noise]
    for k in range(n_scenes):
        rng = np.random.default_rng(seed + k)
        spec, truth = build_scene(rng, TERRAIN_CLASSES[k % len(TERRAIN_CLASSES)])
        renderer = SceneRenderer(spec, *size)
        try:
            for _ in range(frames_per_scene):
                nominal, rendered = draw_pose(rng, profile["tilt_deg"])
                frame = renderer.render(rendered)
                depth = noisy_depth(frame.depth, profile["depth_noise"], profile["dropout"], rng)
                yield EvalFrame(frame, truth, renderer.camera_model(nominal), depth)
        finally:
            renderer.close()


@dataclass
class TerrainScores:
    """What ``evaluate_terrain`` measures, per frame and summarised."""

    labels: list[tuple[str, str]] = field(default_factory=list)  # (true, predicted)
    ious: list[float] = field(default_factory=list)
    boundary_errors: list[float] = field(default_factory=list)  # |predicted - true| [m], both finite
    seconds: list[float] = field(default_factory=list)

    @property
    def class_accuracy(self) -> float:
        return float(np.mean([t == p for t, p in self.labels])) if self.labels else math.nan

    @property
    def passable_iou(self) -> float:
        return float(np.mean(self.ious)) if self.ious else math.nan

    @property
    def boundary_mae(self) -> float:
        return float(np.mean(self.boundary_errors)) if self.boundary_errors else math.nan

    def confusion(self) -> dict[str, dict[str, int]]:
        out = {t: dict.fromkeys(TERRAIN_CLASSES, 0) for t in TERRAIN_CLASSES}
        for t, p in self.labels:
            out[t][p] = out[t].get(p, 0) + 1
        return out

    def summary(self) -> dict:
        return {
            "frames": len(self.labels),
            "class_accuracy": self.class_accuracy,
            "passable_iou": self.passable_iou,
            "boundary_mae_m": self.boundary_mae,
            "ms_per_frame_median": 1e3 * float(np.median(self.seconds)) if self.seconds else math.nan,
            "confusion": self.confusion(),
        }


def evaluate_terrain(
    perceptor, frames: Iterator[EvalFrame], range_x: float = 4.5, half_width: float = 2.0
) -> TerrainScores:
    scores = TerrainScores()
    for item in frames:
        start = time.perf_counter()
        estimate = perceptor.perceive({"depth": item.depth, "rgb": item.frame.rgb}, item.camera)
        score_frame(scores, item, estimate, time.perf_counter() - start, range_x, half_width)
    return scores


def score_frame(
    scores: TerrainScores, item: EvalFrame, estimate, seconds: float, range_x: float = 4.5, half_width: float = 2.0
) -> None:
    """Add one frame's class, passable IoU (inside the map footprint) and boundary error to ``scores``."""
    scores.seconds.append(seconds)
    truth = item.truth
    scores.labels.append((truth.terrain, estimate.label))
    points = item.camera.back_project(item.frame.depth)  # true geometry, nominal mount
    footprint = (points[..., 0] < range_x) & (np.abs(points[..., 1]) < half_width)
    gt = item.frame.walkable & footprint
    pred = estimate.passable_mask & footprint if estimate.passable_mask is not None else np.zeros_like(gt)
    union = (gt | pred).sum()
    scores.ious.append(float((gt & pred).sum() / union) if union else 1.0)
    true_boundary = truth.boundary_x - item.frame.pose.x
    if math.isfinite(true_boundary) and math.isfinite(estimate.boundary_distance) and truth.terrain == estimate.label:
        scores.boundary_errors.append(abs(estimate.boundary_distance - true_boundary))
