"""Mask AP with the standard tool: pycocotools' ``COCOeval`` (``iouType="segm"``).

AP is averaged over IoU thresholds 0.50:0.05:0.95, all areas, at most 100 detections per image, per
category from ``eval.eval["precision"]`` (T x R x K x A x M: IoU thresholds, recall points,
categories, area ranges, max detections), with COCO's -1 for "no ground truth" left out of means.
"""

from __future__ import annotations

import contextlib
import copy
import io

import numpy as np
from pycocotools.coco import COCO
from pycocotools.cocoeval import COCOeval

from gaitstack_perception.scene_classes import OBJECT_CLASSES, check_class_names


def coco_from_dict(data: dict) -> COCO:
    coco = COCO()
    coco.dataset = copy.deepcopy(data)
    with contextlib.redirect_stdout(io.StringIO()):
        coco.createIndex()
    return coco


def mask_ap(ground_truth: dict, detections: list[dict], classes: tuple[str, ...] = OBJECT_CLASSES) -> dict[str, float]:
    """{"mAP": ..., "<class>": AP, ...} of ``detections`` (COCO results: image_id, category_id,
    segmentation RLE, score) against ``ground_truth`` (a COCO dict). A class with no detections at all
    scores 0; a class absent from the ground truth is NaN and left out of the mean."""
    check_class_names(classes, "classes")
    gt = coco_from_dict(ground_truth)
    out: dict[str, float] = {}
    if not detections:
        per_class = {name: 0.0 for name in classes}
        return {"mAP": 0.0, **per_class}
    with contextlib.redirect_stdout(io.StringIO()):
        dt = gt.loadRes(copy.deepcopy(detections))
        evaluator = COCOeval(gt, dt, iouType="segm")
        evaluator.evaluate()
        evaluator.accumulate()
    precision = evaluator.eval["precision"]  # (T, R, K, A, M)
    category_ids = evaluator.params.catIds
    for name in classes:
        k = category_ids.index(OBJECT_CLASSES.index(name) + 1)
        p = precision[:, :, k, 0, -1]
        out[name] = float(np.mean(p[p > -1])) if (p > -1).any() else float("nan")
    values = [v for v in out.values() if np.isfinite(v)]
    out["mAP"] = float(np.mean(values)) if values else float("nan")
    return out
