"""One pass over held-out frames: terrain scores and mask AP of a perceptor, clean or noisy."""

from __future__ import annotations

import time
from collections.abc import Callable

from gaitstack_perception.backend_table import detections_of
from gaitstack_perception.coco_dataset import CATEGORIES, instance_annotations
from gaitstack_perception.coco_eval import mask_ap
from gaitstack_perception.terrain_eval import HELD_OUT_SEED, TerrainScores, scene_frames, score_frame


def evaluate_backend(
    perceptor,
    n_scenes: int,
    *,
    noise: str = "none",
    seed: int = HELD_OUT_SEED,
    frames_per_scene: int = 2,
    size: tuple[int, int] = (160, 120),
    classes: tuple[str, ...] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[TerrainScores, dict[str, float]]:
    """(terrain scores, mask AP per class and mAP over ``classes``) on scenes ``seed ..``."""
    scores = TerrainScores()
    images, annotations, estimates, ids = [], [], [], []
    total = n_scenes * frames_per_scene
    for k, item in enumerate(
        scene_frames(n_scenes, noise=noise, frames_per_scene=frames_per_scene, seed=seed, size=size)
    ):
        start = time.perf_counter()
        estimate = perceptor.perceive({"depth": item.depth, "rgb": item.frame.rgb}, item.camera)
        score_frame(scores, item, estimate, time.perf_counter() - start)
        images.append({"id": k, "width": size[0], "height": size[1]})
        annotations += instance_annotations(item.frame.classes, item.frame.instances, k, len(annotations) + 1, 20)
        estimates.append(estimate)
        ids.append(k)
        if progress is not None:
            progress(k + 1, total)
    ground_truth = {"images": images, "annotations": annotations, "categories": CATEGORIES}
    detections = detections_of(estimates, ids)
    ap = mask_ap(ground_truth, detections, classes) if classes else mask_ap(ground_truth, detections)
    return scores, ap
