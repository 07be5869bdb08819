"""Rendering a warehouse scene with labels: RGB, depth, object classes and instances per pixel."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from gaitstack import OffscreenRGBD, camera_quaternion

from gaitstack_perception.camera_model import CameraModel, upward_facing
from gaitstack_perception.scene_classes import OBJECT_CLASSES, WALKABLE_CLASSES, parse_geom_name


@dataclass(frozen=True)
class CameraPose:
    """Where the camera rig stands: (x, y) [m] on the floor, yaw [deg], eye height [m], pitch down and
    roll [deg]."""

    x: float = 0.0
    y: float = 0.0
    yaw_deg: float = 0.0
    height: float = 1.3
    pitch_deg: float = 30.0
    roll_deg: float = 0.0


@dataclass(frozen=True)
class LabelledFrame:
    """One rendered frame. ``classes`` (H, W) int16: index in OBJECT_CLASSES, -1 for background;
    ``instances`` (H, W) int32: a scene-wide object id (0 for background); ``walkable`` (H, W) bool."""

    rgb: np.ndarray
    depth: np.ndarray
    classes: np.ndarray
    instances: np.ndarray
    walkable: np.ndarray
    pose: CameraPose


class SceneRenderer:
    """Compiles a scene spec once and renders it from any camera pose."""

    def __init__(self, spec: mujoco.MjSpec, width: int = 160, height: int = 120, fov_y: float = 58.0) -> None:
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.width, self.height, self.fov_y = width, height, fov_y
        camera = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, "eye")
        self.model.cam_fovy[camera] = fov_y
        self._camera = camera
        self._renderer = OffscreenRGBD(self.model, camera, width, height)
        n = self.model.ngeom
        self.geom_class = np.full(n + 1, -1, dtype=np.int16)  # index n: "no geom" (label -1)
        self.geom_instance = np.zeros(n + 1, dtype=np.int32)
        self.geom_walkable = np.zeros(n + 1, dtype=bool)
        self.instance_class: dict[int, int] = {}
        ids: dict[tuple[str, int], int] = {}
        for g in range(n):
            parsed = parse_geom_name(self.model.geom(g).name)
            if parsed is None:
                continue
            cls, instance = parsed
            self.geom_walkable[g] = cls in WALKABLE_CLASSES
            if cls in OBJECT_CLASSES:
                self.geom_class[g] = OBJECT_CLASSES.index(cls)
                key = ids.setdefault((cls, instance), len(ids) + 1)
                self.geom_instance[g] = key
                self.instance_class[key] = OBJECT_CLASSES.index(cls)

    def camera_model(self, pose: CameraPose) -> CameraModel:
        return CameraModel(self.width, self.height, self.fov_y, pose.height, pose.pitch_deg)

    def render(self, pose: CameraPose) -> LabelledFrame:
        yaw = math.radians(pose.yaw_deg)
        self.data.mocap_pos[0] = [pose.x, pose.y, pose.height]
        self.data.mocap_quat[0] = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
        self.model.cam_quat[self._camera] = camera_quaternion(pose.pitch_deg, pose.roll_deg)
        mujoco.mj_forward(self.model, self.data)
        frame = self._renderer.render(self.data)
        labels = frame["labels"]  # geom ids, -1 for none: index -1 is the "no geom" row
        upward = upward_facing(self.camera_model(pose).back_project(frame["depth"]))
        return LabelledFrame(
            frame["rgb"],
            frame["depth"],
            self.geom_class[labels],
            self.geom_instance[labels],
            self.geom_walkable[labels] & upward,
            pose,
        )

    def close(self) -> None:
        self._renderer.close()
