"""gaitstack-perception: scenes, labels, the depth-geometry perceptor, COCO data and mask AP."""

from __future__ import annotations

import json
import math

import gaitstack
import numpy as np
import pytest

NO_GL = gaitstack.gl_context_error()
needs_gl = pytest.mark.skipif(NO_GL is not None, reason=NO_GL or "")


def render(terrain: str, seed: int, pose=None, size=(160, 120)):
    from gaitstack_perception.scene_render import CameraPose, SceneRenderer
    from gaitstack_perception.warehouse_scene import build_scene

    spec, truth = build_scene(np.random.default_rng(seed), terrain)
    renderer = SceneRenderer(spec, *size)
    pose = pose or CameraPose(pitch_deg=28.0, height=1.35)
    try:
        return renderer.render(pose), renderer.camera_model(pose), truth
    finally:
        renderer.close()


def test_scenes_are_seeded():
    from gaitstack_perception.warehouse_scene import build_scene

    a, truth_a = build_scene(np.random.default_rng(7))
    b, truth_b = build_scene(np.random.default_rng(7))
    c, _ = build_scene(np.random.default_rng(8))
    assert a.to_xml() == b.to_xml() and truth_a == truth_b
    assert a.to_xml() != c.to_xml()


def test_racks_boxes_and_hydrants_by_a_wall_do_not_stand_inside_each_other():
    """Along each wall the footprints (x extents) of racks, boxes and wall hydrants are disjoint: a
    rack that stood through another, or a box through a rack's lowest board, made shelves that no
    grouping of pixels can separate (experiments/README.md, the grouping oracles)."""
    import mujoco
    from gaitstack_perception.warehouse_scene import build_scene

    overlaps = placed = 0
    for seed in range(60):
        spec, truth = build_scene(np.random.default_rng(seed))
        model = spec.compile()
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        extents: dict[tuple[str, int, float], list[float]] = {}
        for g in range(model.ngeom):
            name = model.geom(g).name
            cls, inst = name.split("__")[:2] if "__" in name else ("", "")
            y = float(data.geom_xpos[g][1])
            if cls not in ("shelf", "box", "hydrant") or abs(abs(y) - (truth.width / 2 - 0.35)) > 0.2:
                continue  # not an object by a wall (a passage's racks, a hydrant out in the corridor)
            if cls == "hydrant" and not name.endswith("body"):
                continue
            half = float(np.abs(data.geom_xmat[g].reshape(3, 3)[0]) @ model.geom_size[g]) if cls != "hydrant" else 0.12
            x = float(data.geom_xpos[g][0])
            lo, hi = extents.setdefault((cls, int(inst), float(np.sign(y))), [x - half, x + half])
            extents[(cls, int(inst), float(np.sign(y)))] = [min(lo, x - half), max(hi, x + half)]
        for side in (-1.0, 1.0):
            spans = sorted(v for k, v in extents.items() if k[2] == side)
            placed += len(spans)
            overlaps += sum(a[1] > b[0] + 1e-9 for a, b in zip(spans, spans[1:]))
    assert placed > 150 and overlaps == 0


@needs_gl
def test_labels_name_classes_and_instances():
    from gaitstack_perception.scene_classes import OBJECT_CLASSES

    frame, _, _ = render("stairs", 3)
    steps = OBJECT_CLASSES.index("steps")
    assert (frame.classes == steps).mean() > 0.05  # the staircase is in view
    # one staircase: one instance id for all its step geoms
    assert len(np.unique(frame.instances[frame.classes == steps])) == 1
    assert np.all(frame.instances[frame.classes == -1] == 0)
    # treads are walkable, risers are not: both are 'steps'
    on_steps = frame.classes == steps
    assert 0.2 < frame.walkable[on_steps].mean() < 0.95


@needs_gl
@pytest.mark.parametrize("seed", [11, 12, 13])
def test_a_known_ramp_gives_its_angle_and_boundary(seed):
    from gaitstack_perception.depth_geometry import DepthGeometry

    frame, camera, truth = render("slope", seed)
    estimate = DepthGeometry().perceive({"depth": frame.depth}, camera)
    assert estimate.label == "slope"
    assert math.degrees(estimate.slope) == pytest.approx(truth.slope_deg, abs=2.0)
    assert estimate.boundary_distance == pytest.approx(truth.boundary_x, abs=0.15)


@needs_gl
@pytest.mark.parametrize("seed", [21, 22, 23])
def test_a_known_staircase_gives_its_step_height(seed):
    from gaitstack_perception.depth_geometry import DepthGeometry

    frame, camera, truth = render("stairs", seed)
    estimate = DepthGeometry().perceive({"depth": frame.depth}, camera)
    assert estimate.label == "stairs"
    assert estimate.step_height == pytest.approx(truth.step_height, abs=0.03)
    assert estimate.boundary_distance == pytest.approx(truth.boundary_x, abs=0.15)


@needs_gl
def test_a_passage_and_flat_ground():
    from gaitstack_perception.depth_geometry import DepthGeometry

    frame, camera, truth = render("passage", 31)
    estimate = DepthGeometry().perceive({"depth": frame.depth}, camera)
    assert estimate.label == "passage" and estimate.boundary_distance == pytest.approx(truth.boundary_x, abs=0.3)
    frame, camera, _ = render("flat", 32)
    estimate = DepthGeometry().perceive({"depth": frame.depth}, camera)
    assert estimate.label == "flat" and math.isinf(estimate.boundary_distance)
    assert estimate.passable_mask.shape == frame.depth.shape and estimate.passable_points.shape[1] == 3


@needs_gl
def test_held_out_terrain_scores_under_heavy_noise():
    """A bounded sample (12 held-out scenes, 3 per class, 24 frames): the full figure is in the README
    (`gaitstack perception eval`)."""
    from gaitstack_perception.depth_geometry import DepthGeometry
    from gaitstack_perception.terrain_eval import evaluate_terrain, scene_frames

    scores = evaluate_terrain(DepthGeometry(), scene_frames(12, noise="heavy"))
    assert len(scores.labels) == 24
    assert scores.class_accuracy >= 0.8
    assert scores.passable_iou >= 0.85


@needs_gl
def test_the_data_set_round_trips_through_pycocotools(tmp_path):
    from gaitstack_perception.coco_dataset import load_depth, write_dataset
    from gaitstack_perception.coco_eval import mask_ap
    from pycocotools.coco import COCO

    coco = write_dataset(tmp_path, 4, seed=5)
    api = COCO(str(tmp_path / "annotations.json"))
    assert sorted(api.getCatIds()) == [1, 2, 3, 4, 5, 6]
    assert len(api.getImgIds()) == 8 and len(api.getAnnIds()) == len(coco["annotations"]) > 8
    for ann in api.loadAnns(api.getAnnIds()[:10]):
        mask = api.annToMask(ann)
        assert mask.sum() == ann["area"] and mask.shape == (120, 160)
    image = coco["images"][0]
    depth = load_depth(tmp_path, image)
    assert depth.shape == (120, 160) and np.isfinite(depth).mean() > 0.5
    assert json.loads((tmp_path / "annotations.json").read_text())["categories"][0]["name"] == "floor"
    # the ground truth as detections scores 1; shifted by 8 px, less
    perfect = [{**a, "score": 1.0} for a in coco["annotations"]]
    assert mask_ap(coco, perfect)["mAP"] == pytest.approx(1.0)
    from gaitstack_perception.coco_dataset import encode_mask

    shifted = [
        {**a, "segmentation": encode_mask(np.roll(api.annToMask(a), 8, axis=1) > 0), "score": 1.0}
        for a in coco["annotations"]
    ]
    assert mask_ap(coco, shifted)["mAP"] < 0.8


def test_an_unknown_class_in_a_prompt_list_is_named():
    from gaitstack_perception.coco_eval import mask_ap

    with pytest.raises(gaitstack.GaitstackError, match="unknown class 'hydrnt'.*Did you mean 'hydrant'"):
        mask_ap({"images": [], "annotations": [], "categories": []}, [], ("floor", "hydrnt"))


def test_threads_are_pinned_to_one_by_default(monkeypatch):
    import cv2
    from gaitstack_perception.threads import pin_threads
    from threadpoolctl import threadpool_info

    monkeypatch.delenv("GAITSTACK_PERCEPTION_THREADS", raising=False)
    assert pin_threads() == 1
    assert cv2.getNumThreads() == 1
    assert all(pool["num_threads"] == 1 for pool in threadpool_info())


def test_the_perceptor_is_registered():
    spec = gaitstack.get_registry().get("perceptors", "depth-geometry")
    perceptor = spec.factory(spec.params())
    assert hasattr(perceptor, "perceive") and spec.provider == "gaitstack-perception"


@needs_gl
def test_the_course_job_scores_each_frame(tmp_path):
    """A short course (a ramp, then a bar): per-frame rows, the plot, the video, and the ramp is seen."""
    import csv

    text = """name = "course-test"
[robot]
name = "humanoid22"
[world]
terrain = [{ name = "flat" }, { name = "slope", params = { angle = 12.0, start_x = 3.0, length = 2.0, plateau = 1.0 } },
  { name = "overhead-bar", params = { x = 8.5, clearance = 1.3, depth = 1.0, thickness = 0.1 } }]
[controller]
name = "pd-hold"
[task]
name = "perceive-course"
params = { start_x = 0.0, end_x = 6.0, speed = 1.0, frame_rate = 2.0, noise = "none" }
"""
    metrics = gaitstack.run_job(gaitstack.loads_manifest(text), out=tmp_path / "course")
    rows = list(csv.DictReader((tmp_path / "course" / "frames.csv").open()))
    assert len(rows) == metrics["frames"] == 13
    assert {"course.png", "masks.mp4", "frames.csv", "metrics.json"} <= {
        p.name for p in (tmp_path / "course").iterdir()
    }
    ahead = [r for r in rows if float(r["x"]) < 2.5]  # the ramp 0.5-3 m ahead
    assert sum(r["estimate"] == "slope" for r in ahead) >= len(ahead) - 1
    assert metrics["recall"]["slope"] >= 0.7


def test_course_truth_from_the_terrain_parameters():
    from types import SimpleNamespace

    from gaitstack_perception.perceive_course import course_truth, truth_at

    features = course_truth(
        [
            ("flat", SimpleNamespace()),
            ("stairs", SimpleNamespace(start_x=5.0, count=4, step_depth=0.3, direction="up")),
            ("overhead-bar", SimpleNamespace(x=10.0, depth=2.0)),
        ]
    )
    assert features == [(5.0, 6.2, "stairs"), (9.0, 11.0, "passage")]
    assert truth_at(features, 0.0, 4.5) == ("flat", math.inf)
    assert truth_at(features, 1.0, 4.5) == ("stairs", 4.0)
    assert truth_at(features, 5.5, 4.5) == ("stairs", 0.0)
    assert truth_at(features, 7.0, 4.5) == ("passage", 2.0)


SHIPPED = __import__("pathlib").Path(__file__).resolve().parents[1] / "src" / "gaitstack_perception" / "models"
WEIGHTS = __import__("pathlib").Path(__file__).resolve().parents[3] / "results" / "perception" / "segmenter"


@pytest.mark.skipif(not (SHIPPED / "segmenter.onnx").is_file(), reason="no segmenter model shipped yet")
@pytest.mark.skipif(__import__("importlib").util.find_spec("torch") is None, reason="needs torch (the 'train' extra)")
def test_the_shipped_segmenter_onnx_equals_torch():
    """The packaged ONNX file against the torch net rebuilt from the committed weights (results/)."""
    if not (WEIGHTS / "segmenter.safetensors").is_file():
        pytest.skip("the training weights are in the repository's results/, not in an installed package")
    import onnxruntime as ort
    import torch
    from gaitstack_perception.segmenter_net import SegmenterNet
    from safetensors.torch import load_file

    meta = json.loads((SHIPPED / "segmenter.json").read_text())
    net = SegmenterNet(len(meta["classes"]), meta["width"], meta.get("instance_heads", False))
    net.load_state_dict(load_file(str(WEIGHTS / "segmenter.safetensors")))
    net.eval()
    x = np.random.default_rng(0).uniform(-0.5, 1.0, size=(1, 5, 120, 160)).astype(np.float32)
    with torch.no_grad():
        ref = [t.numpy() for t in net(torch.from_numpy(x))]
    got = ort.InferenceSession(str(SHIPPED / "segmenter.onnx"), providers=["CPUExecutionProvider"]).run(
        None, {"rgbd": x}
    )
    assert max(float(np.abs(a - b).max()) for a, b in zip(ref, got, strict=True)) <= 1e-4


def test_instances_from_logits_cut_along_borders():
    from gaitstack_perception.segmenter import instances_from_logits

    semantic = np.full((7, 40, 60), -5.0, dtype=np.float32)
    semantic[0] = 5.0  # background
    semantic[4, 5:30, 5:55] = 10.0  # one shelf region ...
    boundary = np.full((40, 60), -5.0, dtype=np.float32)
    boundary[:, 29:31] = 5.0  # ... cut in two by a border
    found = instances_from_logits(semantic, boundary)
    assert [i.label for i in found] == ["shelf", "shelf"]
    assert sorted(int(i.mask.sum()) for i in found) == [25 * 25, 25 * 25]
    assert all(i.score > 0.99 for i in found)
    assert len(instances_from_logits(semantic, boundary, border_logit=6.0)) == 1  # a border only above the logit


def test_instance_borders_lie_between_two_objects_only():
    """A thin board (1 px) against the background is not border; where two objects touch both sides are."""
    from gaitstack_perception.segmenter_training import instance_borders

    inst = np.zeros((6, 8), np.int32)
    inst[2, 1:7] = 3  # a 1 px board in front of the wall (background 0)
    inst[4:6, 1:4], inst[4:6, 4:7] = 5, 6  # two touching objects
    border = instance_borders(inst).astype(bool)
    assert not border[2].any()
    assert border[4:6, 3].all() and border[4:6, 4].all() and border.sum() == 4


def test_object_pixels_are_grouped_by_the_centre_they_vote_for():
    """A shelf seen in two pieces (a box between) is one instance; two touching shelves are two."""
    from gaitstack_perception.segmenter import OFFSET_SCALE_PX, instances_from_logits

    h, w = 40, 80
    semantic = np.full((7, h, w), -5.0, dtype=np.float32)
    semantic[0] = 5.0
    semantic[4, 5:30, 5:20] = 10.0  # shelf A, left piece
    semantic[4, 5:30, 30:45] = 10.0  # shelf A, right piece (columns 20-29: a box in front)
    semantic[4, 5:30, 45:75] = 10.0  # shelf B, touching A's right piece
    boundary = np.full((h, w), -5.0, dtype=np.float32)  # no border predicted anywhere
    center = np.zeros((h, w), np.float32)
    offset = np.zeros((2, h, w), np.float32)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    for (x0, x1), (cx, cy) in (((5, 45), (25.0, 17.0)), ((45, 75), (60.0, 17.0))):
        center[int(cy), int(cx)] = 1.0
        offset[0, 5:30, x0:x1] = (cx - xx[5:30, x0:x1]) / OFFSET_SCALE_PX
        offset[1, 5:30, x0:x1] = (cy - yy[5:30, x0:x1]) / OFFSET_SCALE_PX
    found = instances_from_logits(semantic, boundary, center=center, offset=offset)
    assert [i.label for i in found] == ["shelf", "shelf"]
    assert sorted(int(i.mask.sum()) for i in found) == [25 * 30, 25 * 30]
    left = next(i for i in found if i.mask[10, 10])
    assert left.mask[10, 35] and not left.mask[10, 50]  # both pieces of A, none of B
    # without the centre heads (an older model) the same pixels are connected regions
    plain = instances_from_logits(semantic, boundary)
    assert sorted(int(i.mask.sum()) for i in plain) == [25 * 15, 25 * 45]


def test_centre_targets_point_at_each_instance_centroid():
    from gaitstack_perception.segmenter import OFFSET_SCALE_PX
    from gaitstack_perception.segmenter_training import center_targets

    a = np.zeros((20, 30), bool)
    a[2:6, 2:8] = True  # centroid (x 4.5, y 3.5)
    heat, off = center_targets([a], a.shape)
    assert heat.max() <= 1.0 and np.unravel_index(heat.argmax(), heat.shape) in {(3, 4), (3, 5), (4, 4), (4, 5)}
    votes_x = np.arange(30)[None, :] + OFFSET_SCALE_PX * off[0]
    votes_y = np.arange(20)[:, None] + OFFSET_SCALE_PX * off[1]
    assert np.allclose(votes_x[a], 4.5) and np.allclose(votes_y[a], 3.5)
    assert not off[:, ~a].any()


@needs_gl
@pytest.mark.skipif(
    __import__("importlib").util.find_spec("torch") is None, reason="training needs the 'train' extra (torch)"
)
def test_a_tiny_segmenter_trains_and_exports(tmp_path):
    """Rendering here, training in a child process (torch's compiler stack must load before EGL)."""
    import subprocess
    import sys

    from gaitstack_perception.coco_dataset import write_dataset

    write_dataset(tmp_path / "data", 4, seed=3)
    code = (
        "import sys, json; from pathlib import Path; "
        "from gaitstack_perception.segmenter_training import train_segmenter; "
        "r = train_segmenter(Path(sys.argv[1]), Path(sys.argv[2]), epochs=3, batch=4, width=8, instance_heads=True); "
        "print(json.dumps({'first': r['history'][0]['loss'], 'last': r['history'][-1]['loss'], 'err': r['onnx_vs_torch_max_abs']}))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path / "data"), str(tmp_path / "model")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    record = json.loads(out.stdout.strip().splitlines()[-1])
    assert record["last"] < record["first"]  # the loss falls
    assert record["err"] <= 1e-4
    from gaitstack_perception.segmenter import Segmenter, SegmenterParams

    frame, camera, _ = render("stairs", 5)
    estimate = Segmenter(SegmenterParams(model=str(tmp_path / "model" / "segmenter.onnx"))).perceive(
        {"rgb": frame.rgb, "depth": frame.depth}, camera
    )
    assert estimate.label == "stairs" and estimate.passable_mask is not None


def test_a_missing_segmenter_model_is_named(tmp_path):
    from gaitstack_perception.segmenter import Segmenter, SegmenterParams

    with pytest.raises(gaitstack.GaitstackError, match="segmenter model .* does not exist"):
        Segmenter(SegmenterParams(model=str(tmp_path / "none.onnx")))


def a1_descent(shadows: bool):
    """The corridor ground a1's camera (0.4 m up) sees of 5 cm steps going down from 0.6 m ahead, 25 cm
    treads: (ground, clearance, seen) on 3 cm cells; with ``shadows`` the floor just past each edge is
    out of sight (h d / H long), as a real camera sees it, without them the descent is seen whole."""
    cell, nx, ny = 0.03, 83, 66
    xs = (np.arange(nx) + 0.5) * cell
    steps = np.clip(np.floor((xs - 0.6) / 0.25) + 1, 0, 4)
    ground = np.repeat((-0.05 * steps)[:, None], ny, axis=1)
    seen = np.ones((nx, ny), bool)
    if shadows:
        for k in range(4):
            edge = 0.6 + 0.25 * k
            seen[(xs > edge) & (xs < edge + 0.05 * edge / 0.4)] = False
    return ground, np.full((nx, ny), np.inf), seen


def test_a_descent_whose_step_edges_hide_the_floor_beyond_them_is_stairs():
    from gaitstack_perception.depth_geometry import DepthGeometry, DepthGeometryParams

    a1 = dict(
        cell=0.03,
        range_x=2.5,
        half_width=1.0,
        corridor_half_width=0.15,
        rise_threshold=0.025,
        jump_threshold=0.02,
        flat_tolerance=0.008,
        riser_length=0.12,
        rise_window=0.8,
        max_step=0.08,
    )
    plain = DepthGeometry(DepthGeometryParams(**a1))
    assert plain._classify(*a1_descent(shadows=True))[0] == "slope"  # the misread the option is for
    told = DepthGeometry(DepthGeometryParams(**a1, hidden_drops=2))
    label, confidence, boundary, _, step, _ = told._classify(*a1_descent(shadows=True))
    assert label == "stairs" and confidence >= 0.9
    assert abs(boundary - 0.6) < 0.05 and abs(step - 0.05) < 0.02
    ground, _, seen = a1_descent(shadows=False)  # seen whole: no edge hides anything
    xs = (np.arange(len(ground)) + 0.5) * 0.03
    assert told._hidden_drops(xs, np.where(seen, ground, np.nan)[:, 0]) == []
