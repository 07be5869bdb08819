"""``perceive-course``: carry the robot's head camera through a course and score the perceptor per frame.

The robot is moved kinematically (a scripted base: the stand pose, its pelvis at the nominal height
above the ground under it, upright, facing +x) from ``start_x`` to ``end_x`` at ``speed``; at every
camera frame the ``rgbd-camera`` on ``mount_body`` is read, the perceptor sees it with the nominal
mount, and its estimate is set against the truth of the course. No controller runs: the job tests
perception alone, with the camera where a walking robot's head would be.

Truth: the manifest's terrain features (``slope``, ``stairs``, ``overhead-bar``) and where each
changes the ground: a ramp or staircase from its ``start_x`` to its far end, a bar from
``x - depth / 2`` to ``x + depth / 2`` (a passage). At camera position x the true class is that of
the nearest feature overlapping ``[x, x + view_range]``, else ``flat``; the true boundary distance is
that feature's start minus x (0 when the robot is already on it).

Writes ``frames.csv`` (per frame: t, x, truth, estimate, confidence, boundary distances),
``course.png`` (class along the course, truth against estimate; boundary distance against truth),
``masks.mp4`` (the passable mask over the RGB image, with the class and confidence) when
``video``, and metrics (accuracy, per-class recall, boundary MAE).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np
from gaitstack import (
    GaitstackError,
    Job,
    JobContext,
    Params,
    RGBDCamera,
    RGBDCameraParams,
    RobotDescription,
    build_world,
    component_ref,
)
from pydantic import Field

from gaitstack_perception.camera_model import CameraModel

PerceptorRef = component_ref("perceptors")

FEATURE_CLASSES = {"slope": "slope", "stairs": "stairs", "overhead-bar": "passage"}


class PerceiveCourseParams(Params):
    perceptor: PerceptorRef = Field(
        default_factory=lambda: PerceptorRef.of("depth-geometry"), description="registered perceptor and its params"
    )
    start_x: float = Field(-1.0, description="where the camera starts [m]")
    end_x: float = Field(18.0, description="where it stops [m]")
    speed: float = Field(0.5, gt=0, le=5, description="forward speed of the scripted base [m/s]")
    frame_rate: float = Field(5.0, gt=0, le=60, description="camera frames per second of travel [Hz]")
    view_range: float = Field(4.5, gt=0, description="how far ahead the truth looks for a feature [m]")
    mount_body: str = Field("torso", description="body the camera is fixed to")
    mount_position: tuple[float, float, float] = Field((0.11, 0.0, 0.5), description="camera in that body [m]")
    pitch: float = Field(28.0, ge=0, le=80, description="camera pitch down [deg]")
    width: int = Field(160, ge=32, le=640, description="image width [px]")
    height: int = Field(120, ge=24, le=480, description="image height [px]")
    fov_y: float = Field(58.0, gt=10, lt=120, description="vertical field of view [deg]")
    noise: str = Field("heavy", pattern="^(none|light|heavy)$", description="camera noise profile")
    video: bool = Field(True, description="write masks.mp4")

    def camera_params(self, noise: str | None = None) -> RGBDCameraParams:
        """The head camera these settings describe (``noise``: another profile than theirs)."""
        return RGBDCameraParams(
            width=self.width,
            height=self.height,
            fov_y=self.fov_y,
            mount_body=self.mount_body,
            mount_position=self.mount_position,
            pitch=self.pitch,
            noise=noise or self.noise,
        )


def course_truth(terrains: list[tuple[str, Any]]) -> list[tuple[float, float, str]]:
    """(start, end, class) of every feature of the course, sorted by start [m]. A composite course
    (e.g. gaitstack-scheduler's ``fire-scene``) lists its own through ``params.course_features()``."""
    out = []
    for name, params in terrains:
        if hasattr(params, "course_features"):
            out += list(params.course_features())
            continue
        if name not in FEATURE_CLASSES:
            continue
        if name == "overhead-bar":
            out.append((params.x - params.depth / 2, params.x + params.depth / 2, "passage"))
        elif name == "slope":
            out.append((params.start_x, params.start_x + params.length, "slope"))  # up or down alike
        else:
            n = params.count if params.direction == "up" else params.count - 1
            out.append((params.start_x, params.start_x + n * params.step_depth, "stairs"))
    return sorted(out)


def truth_at(features: list[tuple[float, float, str]], x: float, view_range: float) -> tuple[str, float]:
    """(class, boundary distance [m]) ahead of a camera at x."""
    for start, end, cls in features:
        if end >= x and start <= x + view_range:
            return cls, max(start - x, 0.0)
    return "flat", math.inf


class PerceiveCourse(Job):
    def __init__(self, params: PerceiveCourseParams) -> None:
        self.p = params

    def run_job(self, context: JobContext) -> dict[str, Any]:
        p, manifest, out = self.p, context.manifest, context.out_dir
        out.mkdir(parents=True, exist_ok=True)
        if p.end_x <= p.start_x:
            raise GaitstackError(
                f"end_x ({p.end_x} m) must be beyond start_x ({p.start_x} m)", where="task.params.end_x"
            )
        robot = RobotDescription.from_folder(manifest.robot.spec.folder)
        terrains = [(r.spec.name, r.spec.factory(r.params)) for r in manifest.terrains]
        camera = RGBDCamera(p.camera_params())
        world = build_world(robot, terrains, seed=manifest.model.seed, sensors=[("head", camera)])
        camera.reset(world)
        features = course_truth([(r.spec.name, r.params) for r in manifest.terrains])
        perceptor = p.perceptor.build()
        import mujoco

        data = mujoco.MjData(world.model)
        qpos = world.initial_qpos.copy()
        base = world.indices
        rows, frames = [], []
        step = p.speed / p.frame_rate
        xs = np.arange(p.start_x, p.end_x + 1e-9, step)
        camera_id = mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_CAMERA, camera.camera_name)
        for k, x in enumerate(xs):
            ground = world.ground_height(float(x), 0.0)
            qpos[base.base_qpos : base.base_qpos + 3] = [x, 0.0, ground + robot.config.nominal_base_height]
            qpos[base.base_qpos + 3 : base.base_qpos + 7] = [1.0, 0.0, 0.0, 0.0]
            data.qpos[:] = qpos
            data.time = k / p.frame_rate
            mujoco.mj_forward(world.model, data)
            reading = camera.read(world, data)
            eye = data.cam_xpos[camera_id]
            # the nominal mount the reading carries; the camera's own tilt error (noise profile) stays unknown
            estimate = perceptor.perceive(reading, CameraModel.from_reading(reading))
            true_class, true_boundary = truth_at(features, float(eye[0]), p.view_range)
            rows.append(
                {
                    "t": data.time,
                    "x": float(eye[0]),
                    "truth": true_class,
                    "estimate": estimate.label,
                    "confidence": estimate.confidence,
                    "true_boundary": true_boundary,
                    "boundary": estimate.boundary_distance,
                }
            )
            if p.video:
                frames.append(_overlay(reading["rgb"], estimate, true_class))
        camera.close()
        with (out / "frames.csv").open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
        metrics = _metrics(rows)
        metrics["name"] = manifest.name
        _plot(rows, features, out / "course.png")
        if frames:
            import imageio.v2 as imageio

            imageio.mimsave(out / "masks.mp4", frames, fps=max(int(p.frame_rate * 2), 1), macro_block_size=8)
        metrics["out_dir"] = str(out)
        import json

        (out / "metrics.json").write_text(json.dumps(metrics, indent=1, default=str))
        return metrics


def _metrics(rows: list[dict]) -> dict[str, Any]:
    truth = [r["truth"] for r in rows]
    estimate = [r["estimate"] for r in rows]
    recall = {}
    for cls in sorted(set(truth)):
        idx = [i for i, t in enumerate(truth) if t == cls]
        recall[cls] = float(np.mean([estimate[i] == cls for i in idx]))
    errors = [
        abs(r["boundary"] - r["true_boundary"])
        for r in rows
        if r["truth"] == r["estimate"] and math.isfinite(r["boundary"]) and math.isfinite(r["true_boundary"])
    ]
    return {
        "frames": len(rows),
        "class_accuracy": float(np.mean([t == e for t, e in zip(truth, estimate, strict=True)])),
        "recall": recall,
        "boundary_mae_m": float(np.mean(errors)) if errors else None,
        "mean_confidence": float(np.mean([r["confidence"] for r in rows])),
    }


def _overlay(rgb: np.ndarray, estimate, true_class: str) -> np.ndarray:
    from PIL import Image, ImageDraw

    image = rgb.astype(np.float32)
    if estimate.passable_mask is not None:
        image[estimate.passable_mask] = 0.55 * image[estimate.passable_mask] + 0.45 * np.array([40, 220, 80])
    big = Image.fromarray(image.astype(np.uint8)).resize((rgb.shape[1] * 3, rgb.shape[0] * 3), Image.NEAREST)
    draw = ImageDraw.Draw(big)
    ok = estimate.label == true_class
    text = f"{estimate.label} {estimate.confidence:.2f}  (truth {true_class})"
    draw.rectangle([0, 0, big.width, 18], fill=(0, 0, 0))
    draw.text((4, 3), text, fill=(120, 255, 120) if ok else (255, 120, 120))
    return np.asarray(big)


def _plot(rows: list[dict], features, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gaitstack_perception.scene_classes import TERRAIN_CLASSES

    x = np.array([r["x"] for r in rows])
    level = {c: i for i, c in enumerate(TERRAIN_CLASSES)}
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    ax1.step(x, [level[r["truth"]] for r in rows], where="mid", color="black", lw=2, label="truth")
    ax1.plot(x, [level.get(r["estimate"], -1) for r in rows], "o", ms=3, color="tab:orange", label="estimate")
    ax1.set_yticks(range(len(TERRAIN_CLASSES)), TERRAIN_CLASSES)
    ax1.set_ylabel("terrain ahead")
    ax1.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    for start, end, _ in features:
        for ax in (ax1, ax2):
            ax.axvspan(start, end, color="0.9", zorder=0)
    ax2.plot(x, [r["true_boundary"] for r in rows], color="black", lw=2, label="truth")
    ax2.plot(
        x,
        [r["boundary"] if math.isfinite(r["boundary"]) else np.nan for r in rows],
        "o",
        ms=3,
        color="tab:blue",
        label="estimate",
    )
    ax2.set_ylabel("boundary distance [m]")
    ax2.set_xlabel("camera x along the course [m] (grey: features)")
    ax2.set_ylim(-0.2, 5.0)
    ax2.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
