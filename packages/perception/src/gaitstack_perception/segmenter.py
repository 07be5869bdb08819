"""``segmenter``: instance masks of the six object classes from RGB-D, by a small trained network.

The network (``segmenter_net.SegmenterNet``) runs from its ONNX file with onnxruntime (one thread);
torch is needed only to train it (``gaitstack perception train``). Its outputs become instances here
(``instances_from_logits``):

- surfaces (floor, slope, steps): each class's pixels minus the instance borders, cut into connected
  components (OpenCV), each grown back one pixel into its class;
- countable objects (``THING_CLASSES``), when the model has the centre and offset heads: the centre
  heat map's local maxima (``center_window`` px, above ``center_threshold``) are the instances, and
  each pixel of the class joins the centre nearest to the one it votes for (pixel + offset), so that a
  shelf seen in pieces around the boxes on it is one instance and two touching shelves are two
  (Panoptic-DeepLab's grouping, Cheng et al., CVPR 2020). Models without those heads (the first
  trainings) use connected components for every class.

Instances are kept from ``min_area`` pixels and scored by their mean class probability.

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

from gaitstack_perception.scene_classes import OBJECT_CLASSES, THING_CLASSES

MODELS = Path(__file__).resolve().parent / "models"
DEPTH_SCALE = math.log1p(10.0)
CENTER_SIGMA_PX = 2.5
"""Spread of the centre heat map's Gaussians [px at the training resolution] (instance heads)."""
OFFSET_SCALE_PX = 16.0
"""Instance-head offsets are regressed in units of this many pixels."""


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
    semantic: np.ndarray,
    boundary: np.ndarray,
    min_area: int = 20,
    classes: tuple[str, ...] = OBJECT_CLASSES,
    center: np.ndarray | None = None,
    offset: np.ndarray | None = None,
    center_threshold: float = 0.1,
    center_window: int = 5,
    border_logit: float = 0.0,
) -> list[InstanceMask]:
    """Instance masks from (1 + C, H, W) semantic and (H, W) boundary logits, and where given the
    (H, W) centre heat map and (2, H, W) offsets [``OFFSET_SCALE_PX``] that group countable objects."""
    z = semantic - semantic.max(axis=0, keepdims=True)
    prob = np.exp(z)
    prob /= prob.sum(axis=0, keepdims=True)
    label = prob.argmax(axis=0)
    border = boundary > border_logit
    peaks = _center_peaks(center, center_threshold, center_window) if center is not None else None
    out = []
    kernel = np.ones((3, 3), np.uint8)
    for c, name in enumerate(classes, start=1):
        of_class = label == c
        if of_class.sum() < min_area:
            continue
        if peaks is not None and offset is not None and name in THING_CLASSES and len(peaks):
            masks = _grouped_by_centre(of_class, offset, peaks)
        else:
            count, parts, stats, _ = cv2.connectedComponentsWithStats(
                (of_class & ~border).astype(np.uint8), connectivity=4
            )
            masks = [
                (cv2.dilate((parts == k).astype(np.uint8), kernel) > 0) & of_class
                for k in range(1, count)
                if stats[k, cv2.CC_STAT_AREA] >= min_area // 2
            ]
        for mask in masks:
            if mask.sum() >= min_area:
                out.append(InstanceMask(name, float(prob[c][mask].mean()), mask))
    return out


def _center_peaks(center: np.ndarray, threshold: float, window: int) -> np.ndarray:
    """(K, 2) (x, y) pixel positions of the heat map's local maxima above ``threshold``."""
    local_max = cv2.dilate(center.astype(np.float32), np.ones((window, window), np.uint8))
    ys, xs = np.nonzero((center >= local_max) & (center > threshold))
    return np.stack([xs, ys], axis=1).astype(np.float32)


def _grouped_by_centre(of_class: np.ndarray, offset: np.ndarray, peaks: np.ndarray) -> list[np.ndarray]:
    """The class's pixels split by the centre each votes for: (H, W) bool masks, one per centre used."""
    ys, xs = np.nonzero(of_class)
    votes = np.stack([xs + OFFSET_SCALE_PX * offset[0, ys, xs], ys + OFFSET_SCALE_PX * offset[1, ys, xs]], axis=1)
    nearest = ((votes[:, None, :] - peaks[None, :, :]) ** 2).sum(axis=2).argmin(axis=1)
    masks = []
    for k in np.unique(nearest):
        mask = np.zeros(of_class.shape, bool)
        chosen = nearest == k
        mask[ys[chosen], xs[chosen]] = True
        masks.append(mask)
    return masks


class SegmenterParams(Params):
    model: str = Field("", description="ONNX model file; default the packaged models/segmenter.onnx")
    min_area: int = Field(20, ge=1, description="smallest instance kept [px]")
    center_threshold: float = Field(
        0.1, gt=0.0, lt=1.0, description="a centre heat-map peak above this is an object instance"
    )
    center_window: int = Field(5, ge=3, description="side of the window a centre peak is the maximum of [px]")
    border_logit: float = Field(
        0.0, description="a pixel whose boundary logit is above this is a border instances are cut along (0: p > 0.5)"
    )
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

    def logits(self, rgb: np.ndarray, depth: np.ndarray) -> dict[str, np.ndarray]:
        """The network's outputs for one frame: semantic (1 + C, H, W), boundary (H, W) and, for models
        that have them, center (H, W) and offset (2, H, W)."""
        outputs = self.session.run(None, {"rgbd": encode_input(rgb, depth)})
        names = [o.name for o in self.session.get_outputs()]
        found = {name: value[0] for name, value in zip(names, outputs, strict=True)}
        found["boundary"] = found["boundary"][0]
        if "center" in found:
            found["center"] = found["center"][0]
        return found

    def perceive(self, reading: dict[str, np.ndarray], camera=None) -> TerrainEstimate:
        if "rgb" not in reading:
            raise GaitstackError("the segmenter needs an RGB image in the reading", where="perceptor")
        out = self.logits(reading["rgb"], reading["depth"])
        instances = tuple(
            instances_from_logits(
                out["semantic"],
                out["boundary"],
                self.p.min_area,
                tuple(self.meta["classes"]),
                out.get("center"),
                out.get("offset"),
                self.p.center_threshold,
                self.p.center_window,
                self.p.border_logit,
            )
        )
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
