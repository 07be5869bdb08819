"""Rendered warehouse frames as a COCO instance-segmentation data set, labelled exactly.

Layout of a data set folder::

    annotations.json     COCO: images, annotations (RLE masks, bbox, area), categories (the six classes)
    images/000000.png    RGB
    depth/000000.png     depth, uint16 millimetres (0: no return; beyond 65.5 m: 65535)

Each image record also carries what the terrain perceptors need and are scored on: ``terrain``,
``boundary_distance`` [m] (null for flat), ``camera`` (height [m], pitch [deg], fov_y [deg]: the
nominal mount), ``scene_seed`` and ``noise``. Objects smaller than ``min_area`` visible pixels are
left out (as COCO leaves out what annotators cannot see). Masks are the visible pixels of an instance:
smoke in front of a shelf hides that part of it.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
from PIL import Image
from pycocotools import mask as mask_utils

from gaitstack_perception.scene_classes import OBJECT_CLASSES, TERRAIN_CLASSES
from gaitstack_perception.terrain_eval import scene_frames

CATEGORIES = [{"id": k + 1, "name": name, "supercategory": "warehouse"} for k, name in enumerate(OBJECT_CLASSES)]


def encode_mask(mask: np.ndarray) -> dict:
    """COCO RLE of a (H, W) bool mask, with the counts as text (JSON-ready)."""
    rle = mask_utils.encode(np.asfortranarray(mask.astype(np.uint8)))
    rle["counts"] = rle["counts"].decode("ascii")
    return rle


def instance_annotations(
    classes: np.ndarray, instances: np.ndarray, image_id: int, first_id: int, min_area: int
) -> list[dict]:
    """COCO annotations of every object instance visible in one frame (ids from ``first_id``)."""
    out = []
    for instance in np.unique(instances):
        if instance == 0:
            continue
        mask = instances == instance
        area = int(mask.sum())
        if area < min_area:
            continue
        category = int(np.bincount(classes[mask].astype(np.int64) + 1).argmax()) - 1
        rle = encode_mask(mask)
        out.append(
            {
                "id": first_id + len(out),
                "image_id": image_id,
                "category_id": category + 1,
                "segmentation": rle,
                "area": area,
                "bbox": [float(v) for v in mask_utils.toBbox(rle)],
                "iscrowd": 0,
            }
        )
    return out


def write_dataset(
    out: Path,
    n_scenes: int,
    *,
    seed: int,
    frames_per_scene: int = 2,
    size: tuple[int, int] = (160, 120),
    noise: str = "none",
    min_area: int = 20,
    progress: Callable[[int, int], None] | None = None,
) -> dict:
    """Render ``n_scenes`` scenes (seeds ``seed ..``, terrain classes in turn) into ``out``; returns the
    COCO dict it wrote to ``out/annotations.json``."""
    (out / "images").mkdir(parents=True, exist_ok=True)
    (out / "depth").mkdir(exist_ok=True)
    images, annotations = [], []
    total = n_scenes * frames_per_scene
    for k, item in enumerate(
        scene_frames(n_scenes, noise=noise, frames_per_scene=frames_per_scene, seed=seed, size=size)
    ):
        frame, camera = item.frame, item.camera
        name = f"{k:06d}.png"
        Image.fromarray(frame.rgb).save(out / "images" / name)
        depth_mm = np.where(np.isfinite(item.depth), np.clip(item.depth * 1000.0, 0, 65535), 65535).astype(np.uint16)
        Image.fromarray(depth_mm).save(out / "depth" / name)
        boundary = item.truth.boundary_x - frame.pose.x
        images.append(
            {
                "id": k,
                "file_name": f"images/{name}",
                "depth_file": f"depth/{name}",
                "width": size[0],
                "height": size[1],
                "terrain": item.truth.terrain,
                "boundary_distance": boundary if math.isfinite(boundary) else None,
                "camera": {"height": camera.height, "pitch_deg": camera.pitch_deg, "fov_y_deg": camera.fov_y_deg},
                "scene_seed": seed + k // frames_per_scene,
                "noise": noise,
            }
        )
        annotations += instance_annotations(frame.classes, frame.instances, k, len(annotations) + 1, min_area)
        if progress is not None:
            progress(k + 1, total)
    coco = {
        "info": {
            "description": "gaitstack-perception rendered warehouse scenes",
            "terrain_classes": list(TERRAIN_CLASSES),
        },
        "images": images,
        "annotations": annotations,
        "categories": CATEGORIES,
    }
    (out / "annotations.json").write_text(json.dumps(coco))
    return coco


def load_depth(folder: Path, image: dict) -> np.ndarray:
    """The depth [m] (H, W) float32 of one image record: 0 where there was no return, inf beyond range."""
    raw = np.asarray(Image.open(folder / image["depth_file"]), dtype=np.float32)
    return np.where(raw >= 65535, np.inf, raw / 1000.0).astype(np.float32)
