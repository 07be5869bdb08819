"""``segmenter``: instance masks of the six object classes from RGB-D, by a small trained network.

The network (``segmenter_net.SegmenterNet``) runs from its ONNX file with onnxruntime (one thread);
torch is needed only to train it (``gaitstack perception train``). Its semantic and boundary outputs
become instances here: each class's pixels minus the instance borders, cut into connected components
(OpenCV), each grown back one pixel into its class, kept from ``min_area`` pixels, scored by its mean
class probability.

The terrain fields (class, boundary distance, passable region) come from the ``depth-geometry``
perceptor on the same depth image (``fuse_geometry``): the network names objects, geometry measures
the ground. The model file is package data (``models/segmenter.onnx`` with ``segmenter.json``: classes,
input encoding, how it was trained); ``model`` names another one.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import cv2
import numpy as np
from gaitstack import GaitstackError, InstanceMask, Params, TerrainEstimate
from pydantic import Field

from gaitstack_perception.scene_classes import OBJECT_CLASSES

MODELS = Path(__file__).resolve().parent / "models"
DEPTH_SCALE = math.log1p(10.0)


def encode_input(rgb: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """(1, 5, H, W) float32 network input of an RGB (H, W, 3) uint8 and depth (H, W) [m] image."""
    valid = np.isfinite(depth) & (depth > 0)
    d = np.where(valid, np.log1p(np.clip(np.nan_to_num(depth, posinf=10.0), 0, 10.0)) / DEPTH_SCALE, 0.0)
    x = np.concatenate(
        [
            rgb.astype(np.float32).transpose(2, 0, 1) / 255.0 - 0.5,
            d[None].astype(np.float32),
            valid[None].astype(np.float32),
        ]
    )
    return x[None].astype(np.float32)


def instances_from_logits(
    semantic: np.ndarray, boundary: np.ndarray, min_area: int = 20, classes: tuple[str, ...] = OBJECT_CLASSES
) -> list[InstanceMask]:
    """Instance masks from (1 + C, H, W) semantic and (H, W) boundary logits."""
    z = semantic - semantic.max(axis=0, keepdims=True)
    prob = np.exp(z)
    prob /= prob.sum(axis=0, keepdims=True)
    label = prob.argmax(axis=0)
    border = boundary > 0.0
    out = []
    kernel = np.ones((3, 3), np.uint8)
    for c, name in enumerate(classes, start=1):
        of_class = label == c
        if of_class.sum() < min_area:
            continue
        count, parts, stats, _ = cv2.connectedComponentsWithStats((of_class & ~border).astype(np.uint8), connectivity=4)
        for k in range(1, count):
            if stats[k, cv2.CC_STAT_AREA] < min_area // 2:
                continue
            mask = cv2.dilate((parts == k).astype(np.uint8), kernel) > 0
            mask &= of_class
            if mask.sum() < min_area:
                continue
            out.append(InstanceMask(name, float(prob[c][mask].mean()), mask))
    return out


class SegmenterParams(Params):
    model: str = Field("", description="ONNX model file; default the packaged models/segmenter.onnx")
    min_area: int = Field(20, ge=1, description="smallest instance kept [px]")
    fuse_geometry: bool = Field(True, description="terrain class, boundary and passable region from depth-geometry")


class Segmenter:
    def __init__(self, params: SegmenterParams | None = None) -> None:
        self.p = params or SegmenterParams()
        path = Path(self.p.model) if self.p.model else MODELS / "segmenter.onnx"
        if not path.is_file():
            raise GaitstackError(
                f"segmenter model '{path}' does not exist",
                where="perceptor.params.model",
                fix="Train one with `gaitstack perception train`, or name an ONNX file",
            )
        meta_path = path.with_suffix(".json")
        self.meta = json.loads(meta_path.read_text()) if meta_path.is_file() else {"classes": list(OBJECT_CLASSES)}
        import onnxruntime as ort

        options = ort.SessionOptions()
        options.intra_op_num_threads = 1
        options.inter_op_num_threads = 1
        try:
            self.session = ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
        except Exception as exc:
            raise GaitstackError(f"cannot load the segmenter model: {exc}", where=str(path)) from None
        self._geometry = None
        if self.p.fuse_geometry:
            from gaitstack_perception.depth_geometry import DepthGeometry

            self._geometry = DepthGeometry()

    def logits(self, rgb: np.ndarray, depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        semantic, boundary = self.session.run(None, {"rgbd": encode_input(rgb, depth)})
        return semantic[0], boundary[0, 0]

    def perceive(self, reading: dict[str, np.ndarray], camera=None) -> TerrainEstimate:
        if "rgb" not in reading:
            raise GaitstackError("the segmenter needs an RGB image in the reading", where="perceptor")
        semantic, boundary = self.logits(reading["rgb"], reading["depth"])
        instances = tuple(instances_from_logits(semantic, boundary, self.p.min_area, tuple(self.meta["classes"])))
        if self._geometry is not None and camera is not None:
            base = self._geometry.perceive(reading, camera)
            return TerrainEstimate(
                base.label,
                base.confidence,
                base.slope,
                base.step_height,
                base.clearance,
                base.boundary_distance,
                base.passable_mask,
                base.passable_points,
                instances,
            )
        return TerrainEstimate(label="flat", confidence=0.0, instances=instances)
