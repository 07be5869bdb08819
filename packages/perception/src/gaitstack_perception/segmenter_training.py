"""Training the segmenter on a rendered COCO data set (torch; one thread), exporting it to ONNX.

Targets per image, from the data set's instance masks: ``semantic`` (H, W) class index (0 background,
1 + the class's index) and ``boundary`` (H, W) 1 on pixels of an object whose 4-neighbour belongs to
another object instance (the borders instances are cut along; the background does not count), and, for a net with ``instance_heads``, for
the instances of the countable classes (``THING_CLASSES``) ``center`` (H, W), a Gaussian of ``CENTER_SIGMA_PX`` around each
instance's centroid (the maximum where two overlap), and ``offset`` (2, H, W), (centroid - pixel) /
``OFFSET_SCALE_PX`` on the instance's pixels. Loss: cross-entropy on the semantic logits with class
weights ``(median frequency / frequency) ** 0.5`` (hydrants and exit signs are rare) plus
``boundary_weight`` x binary cross-entropy on the boundary logit (positive weight 5), plus
``center_weight`` x the mean squared centre error and ``offset_weight`` x the mean absolute offset
error over object pixels (Panoptic-DeepLab's losses: its centre weight, 200; an offset weight of 1 per
``OFFSET_SCALE_PX``, heavier than its 0.01 per pixel, since the grouping is what this head is for). AdamW with a one-cycle learning rate; random horizontal flips (the x offsets change sign).
``init`` starts from another training's weights (heads it lacks start fresh). The exported ONNX file
takes ``rgbd`` (1, 5, H, W) and returns ``semantic``, ``boundary``, ``center`` and ``offset``; its
outputs are checked against torch's before it is written.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from gaitstack import GaitstackError
from PIL import Image

from gaitstack_perception.coco_dataset import load_depth
from gaitstack_perception.scene_classes import OBJECT_CLASSES, THING_CLASSES
from gaitstack_perception.segmenter import encode_input

OUTPUTS = ("semantic", "boundary", "center", "offset")
"""The exported model's outputs, in order (the last two with instance heads only)."""
THING_IDS = frozenset(1 + OBJECT_CLASSES.index(name) for name in THING_CLASSES)
"""COCO category ids of the countable classes."""


def load_training_arrays(folder: Path) -> tuple[np.ndarray, ...]:
    """(inputs (N, 5, H, W) float16, semantic (N, H, W) uint8, boundary (N, H, W) uint8, center
    (N, H, W) float16, offset (N, 2, H, W) float16) of a data set."""
    from pycocotools import mask as mask_utils

    path = folder / "annotations.json"
    if not path.is_file():
        raise GaitstackError(
            f"no annotations.json in '{folder}'", where="--data", fix="Write one with `gaitstack perception dataset`"
        )
    coco = json.loads(path.read_text())
    by_image: dict[int, list[dict]] = {}
    for ann in coco["annotations"]:
        by_image.setdefault(ann["image_id"], []).append(ann)
    inputs, semantic, boundary, center, offset = [], [], [], [], []
    for image in coco["images"]:
        rgb = np.asarray(Image.open(folder / image["file_name"]).convert("RGB"))
        depth = load_depth(folder, image)
        inputs.append(encode_input(rgb, depth)[0].astype(np.float16))
        sem = np.zeros(depth.shape, np.uint8)
        inst = np.zeros(depth.shape, np.int32)
        things = []
        for ann in by_image.get(image["id"], []):
            m = mask_utils.decode(ann["segmentation"]).astype(bool)
            sem[m] = ann["category_id"]
            inst[m] = ann["id"]
            if ann["category_id"] in THING_IDS:
                things.append(m)
        semantic.append(sem)
        boundary.append(instance_borders(inst))
        heat, off = center_targets(things, depth.shape)
        center.append(heat.astype(np.float16))
        offset.append(off.astype(np.float16))
    return np.stack(inputs), np.stack(semantic), np.stack(boundary), np.stack(center), np.stack(offset)


def center_targets(masks: list[np.ndarray], shape: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """(center (H, W), offset (2, H, W)) targets of instance masks (H, W) bool: a Gaussian around each
    centroid, the maximum where two overlap; on each instance's pixels its (centroid - pixel) in
    ``OFFSET_SCALE_PX`` units, (x, y)."""
    from gaitstack_perception.segmenter import CENTER_SIGMA_PX, OFFSET_SCALE_PX

    h, w = shape[:2]
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    heat = np.zeros((h, w), np.float32)
    off = np.zeros((2, h, w), np.float32)
    for m in masks:
        cy, cx = yy[m].mean(), xx[m].mean()
        heat = np.maximum(heat, np.exp(-((xx - cx) ** 2 + (yy - cy) ** 2) / (2 * CENTER_SIGMA_PX**2)))
        off[0][m] = (cx - xx[m]) / OFFSET_SCALE_PX
        off[1][m] = (cy - yy[m]) / OFFSET_SCALE_PX
    return heat, off


def instance_borders(instances: np.ndarray) -> np.ndarray:
    """(H, W) uint8: object pixels with a 4-neighbour of another object instance. Background (0)
    neighbours do not count: a rack's boards are 1-2 px thick, and an outline against the wall
    would make all of them border, which cutting removes (the racks fell apart into posts)."""
    out = np.zeros(instances.shape, bool)
    objects = instances > 0
    down = (instances[1:] != instances[:-1]) & objects[1:] & objects[:-1]  # vertical pairs of two objects
    out[1:] |= down
    out[:-1] |= down
    right = (instances[:, 1:] != instances[:, :-1]) & objects[:, 1:] & objects[:, :-1]  # side by side
    out[:, 1:] |= right
    out[:, :-1] |= right
    return out.astype(np.uint8)


def train_segmenter(
    data: Path | list[Path],
    out: Path,
    *,
    epochs: int = 12,
    batch: int = 16,
    lr: float = 3e-3,
    width: int = 16,
    boundary_weight: float = 0.5,
    center_weight: float = 200.0,
    offset_weight: float = 1.0,
    instance_heads: bool = False,
    init: Path | None = None,
    seed: int = 0,
    progress: Callable[[int, int, float], None] | None = None,
) -> dict:
    """Train on ``data`` (a COCO folder, or several: their frames pooled), write ``out/segmenter.onnx``, ``segmenter.json`` and the
    weights ``segmenter.safetensors``; returns the training record."""
    import torch
    from safetensors.torch import save_file

    from gaitstack_perception.segmenter_net import SegmenterNet

    torch.set_num_threads(1)
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    folders = [data] if isinstance(data, Path) else list(data)
    parts = [load_training_arrays(folder) for folder in folders]
    x, sem, bnd, ctr, off = (np.concatenate([part[k] for part in parts]) for k in range(5))
    thing_ids = torch.tensor(sorted(THING_IDS))
    n = len(x)
    counts = np.bincount(sem.ravel(), minlength=1 + len(OBJECT_CLASSES)).astype(np.float64) + 1.0
    weights = (np.median(counts) / counts) ** 0.5
    net = SegmenterNet(len(OBJECT_CLASSES), width, instance_heads)
    if init is not None:
        _load_init(net, init)
    optimiser = torch.optim.AdamW(net.parameters(), lr=lr, weight_decay=1e-4)
    steps = epochs * max(n // batch, 1)
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimiser, max_lr=lr, total_steps=steps)
    ce = torch.nn.CrossEntropyLoss(weight=torch.tensor(weights, dtype=torch.float32))
    bce = torch.nn.BCEWithLogitsLoss(pos_weight=torch.tensor(5.0))
    history = []
    start = time.perf_counter()
    step = 0
    for epoch in range(epochs):
        order = rng.permutation(n)
        losses = []
        net.train()
        for b in range(n // batch):
            idx = order[b * batch : (b + 1) * batch]
            xb = torch.from_numpy(x[idx].astype(np.float32))
            sb = torch.from_numpy(sem[idx].astype(np.int64))
            bb = torch.from_numpy(bnd[idx].astype(np.float32))
            cb = torch.from_numpy(ctr[idx].astype(np.float32))
            ob = torch.from_numpy(off[idx].astype(np.float32))
            if rng.random() < 0.5:
                xb, sb, bb, cb, ob = xb.flip(-1), sb.flip(-1), bb.flip(-1), cb.flip(-1), ob.flip(-1)
                ob = torch.stack([-ob[:, 0], ob[:, 1]], dim=1)  # x offsets point the other way
            semantic, boundary, *instance = net(xb)
            loss = ce(semantic, sb) + boundary_weight * bce(boundary[:, 0], bb)
            if instance:
                center, offset = instance
                on_thing = torch.isin(sb, thing_ids).unsqueeze(1).float()
                offset_error = ((offset - ob).abs() * on_thing).sum() / (2 * on_thing.sum()).clamp(min=1.0)
                loss = loss + center_weight * ((center[:, 0] - cb) ** 2).mean() + offset_weight * offset_error
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            schedule.step()
            losses.append(loss.item())
            step += 1
            if progress is not None:
                progress(step, steps, losses[-1])
        history.append({"epoch": epoch + 1, "loss": float(np.mean(losses))})
    seconds = time.perf_counter() - start
    out.mkdir(parents=True, exist_ok=True)
    net.eval()
    save_file({k: v.contiguous() for k, v in net.state_dict().items()}, str(out / "segmenter.safetensors"))
    onnx_error = export_onnx(net, out / "segmenter.onnx", x[:1].astype(np.float32), instance_heads)
    record = {
        "classes": list(OBJECT_CLASSES),
        "input": "rgbd (1, 5, H, W): RGB / 255 - 0.5, log1p(depth m, <= 10) / log1p(10), depth valid",
        "width": width,
        "parameters": int(sum(p.numel() for p in net.parameters())),
        "train_frames": int(n),
        "data": [str(folder) for folder in folders],
        "epochs": epochs,
        "batch": batch,
        "lr": lr,
        "loss_weights": {"boundary": boundary_weight, "center": center_weight, "offset": offset_weight},
        "init": str(init) if init is not None else None,
        "instances": {  # how segmenter.instances_from_logits groups this model's pixels
            "grouped_by_centre": list(THING_CLASSES) if instance_heads else [],
            "connected_regions": [c for c in OBJECT_CLASSES if c not in THING_CLASSES or not instance_heads],
        },
        "seed": seed,
        "train_seconds": seconds,
        "history": history,
        "onnx_vs_torch_max_abs": onnx_error,
    }
    (out / "segmenter.json").write_text(json.dumps(record, indent=1))
    return record


def _load_init(net, folder: Path) -> None:
    """Weights of another training (``segmenter.safetensors`` in ``folder``); heads it lacks stay fresh."""
    from safetensors.torch import load_file

    path = folder / "segmenter.safetensors" if folder.is_dir() else folder
    if not path.is_file():
        raise GaitstackError(
            f"no segmenter weights at '{path}'",
            where="--init",
            fix="Name a training's output folder (segmenter.safetensors) or the file itself",
        )
    own = net.state_dict()
    loaded = load_file(str(path))
    wrong = [k for k, v in loaded.items() if k in own and own[k].shape != v.shape]
    if wrong:
        raise GaitstackError(
            f"the weights in '{path}' are for another net shape: {', '.join(wrong[:3])}",
            where="--init",
            fix="Train with the width those weights were trained with (segmenter.json's width)",
        )
    net.load_state_dict(loaded, strict=False)


def export_onnx(net, path: Path, sample: np.ndarray, instance_heads: bool = False) -> float:
    """Export with a dynamic image size; return the largest |ONNX - torch| over both outputs on ``sample``."""
    import onnxruntime as ort
    import torch

    tensor = torch.from_numpy(sample)
    outputs = OUTPUTS if instance_heads else OUTPUTS[:2]
    torch.onnx.export(
        net,
        (tensor,),
        str(path),
        input_names=["rgbd"],
        output_names=list(outputs),
        dynamic_axes={name: {2: "h", 3: "w"} for name in ("rgbd", *outputs)},
        opset_version=17,
        dynamo=False,
    )
    with torch.no_grad():
        ref = [t.numpy() for t in net(tensor)]
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    got = session.run(None, {"rgbd": sample})
    return float(max(np.abs(a - b).max() for a, b in zip(ref, got, strict=True)))
