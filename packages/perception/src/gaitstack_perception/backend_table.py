"""The comparison table: the published rows beside this package's backends on held-out scenes.

Published (the method's own real images; mask AP@[.5:.95]): YOLOv11 and fine-tuned Grounded SAM2.
Ours: rendered held-out scenes, exact labels, the same six classes and the same metric (pycocotools
COCOeval, segm). A backend without object classes scores only the classes it can output; its row
says so.
"""

from __future__ import annotations

import math

from gaitstack_perception.coco_dataset import encode_mask
from gaitstack_perception.scene_classes import OBJECT_CLASSES

PUBLISHED = {
    "YOLOv11 (published)": {
        "mAP": 0.911,
        "floor": 0.892,
        "slope": 0.890,
        "steps": 0.891,
        "shelf": 0.930,
        "hydrant": 0.892,
        "exit": 0.969,
    },
    "Grounded SAM2 fine-tuned (published)": {
        "mAP": 0.933,
        "floor": 0.900,
        "slope": 0.915,
        "steps": 0.916,
        "shelf": 0.942,
        "hydrant": 0.944,
        "exit": 0.982,
    },
}


def detections_of(estimates: list, image_ids: list[int]) -> list[dict]:
    """COCO results from TerrainEstimate.instances, one list entry per image."""
    out = []
    for image_id, estimate in zip(image_ids, estimates, strict=True):
        for instance in estimate.instances:
            out.append(
                {
                    "image_id": image_id,
                    "category_id": OBJECT_CLASSES.index(instance.label) + 1,
                    "segmentation": encode_mask(instance.mask),
                    "score": float(instance.score),
                }
            )
    return out


def markdown_table(rows: dict[str, dict[str, float]], notes: dict[str, str] | None = None) -> str:
    notes = notes or {}
    head = "| method | mAP | " + " | ".join(OBJECT_CLASSES) + " | note |"
    lines = [head, "|" + "---|" * (len(OBJECT_CLASSES) + 3)]
    for name, row in rows.items():
        cells = [_fmt(row.get("mAP"))] + [_fmt(row.get(c)) for c in OBJECT_CLASSES]
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {notes.get(name, '')} |")
    return "\n".join(lines)


def _fmt(value: float | None) -> str:
    return "—" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.3f}"
