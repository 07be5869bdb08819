"""``rgbd-camera``: a body-mounted RGB-D camera with per-pixel geom labels and noise profiles.

The camera is added to the mount body in the MjSpec: at ``mount_position`` [m] in the body frame,
looking along the body's +x axis pitched down by ``pitch`` [deg] (MuJoCo cameras look along their
-z axis with +y up). Readings: ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 [m] and ``labels``
(H, W) int32 geom ids, plus ``t`` [s] and the nominal mount for a perceptor: ``camera_height`` [m]
above the ground under the robot's base, ``pitch_deg`` and ``fov_y_deg``.

Noise (the profile, or the explicit ``depth_noise`` / ``dropout`` / ``tilt_deg`` values):
- depth noise: ``d' = d (1 + sigma n)``, n ~ N(0, 1) per pixel (range-proportional, as stereo and
  time-of-flight sensors are);
- dropout: a fraction of pixels read 0 m (no return), as real depth images have holes;
- mount tilt: the camera's pitch and roll are off by U(-tilt, tilt) [deg], drawn once per run from
  the sensor's RNG stream, unknown to anything that reads the images (a mis-calibrated mount).
RGB and labels are exact.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal

import mujoco
import numpy as np
from pydantic import Field

from gaitstack.errors import GaitstackError
from gaitstack.sensors.offscreen_rgbd import OffscreenRGBD
from gaitstack.sensors.sensor import Sensor, SensorReading
from gaitstack.specs import Params

if TYPE_CHECKING:
    from gaitstack.robot import RobotDescription
    from gaitstack.world.builder import World

NOISE_PROFILES: dict[str, dict[str, float]] = {
    "none": {"depth_noise": 0.0, "dropout": 0.0, "tilt_deg": 0.0},
    "light": {"depth_noise": 0.005, "dropout": 0.02, "tilt_deg": 1.0},
    "heavy": {"depth_noise": 0.02, "dropout": 0.10, "tilt_deg": 3.0},
}
"""Depth noise (fraction of range, 1 sigma), pixel dropout (fraction) and mount tilt (deg) per profile."""


class RGBDCameraParams(Params):
    width: int = Field(160, ge=16, le=2048, description="image width [px]")
    height: int = Field(120, ge=16, le=2048, description="image height [px]")
    fov_y: float = Field(58.0, gt=5, lt=170, description="vertical field of view [deg]")
    rate_hz: float = Field(10.0, gt=0, le=1000, description="frames per second of simulated time")
    record_hz: float = Field(1.0, ge=0, le=1000, description="frames per second kept in the run folder (0: none)")
    mount_body: str = Field("", description="body the camera is fixed to; default the robot's base body")
    mount_position: tuple[float, float, float] = Field(
        (0.1, 0.0, 0.1), description="camera position in the mount body's frame [m]"
    )
    pitch: float = Field(30.0, ge=-90, le=90, description="downward pitch from the body's +x axis [deg]")
    noise: Literal["none", "light", "heavy"] = Field("none", description="noise profile (see NOISE_PROFILES)")
    depth_noise: float | None = Field(None, ge=0, le=1, description="override: depth noise, fraction of range")
    dropout: float | None = Field(None, ge=0, le=1, description="override: fraction of pixels with no depth")
    tilt_deg: float | None = Field(None, ge=0, le=45, description="override: mount tilt bound [deg]")


class RGBDCamera(Sensor):
    def __init__(self, params: RGBDCameraParams) -> None:
        self.params = params
        self.rate_hz, self.record_hz = params.rate_hz, params.record_hz
        profile = NOISE_PROFILES[params.noise]
        self.depth_noise = profile["depth_noise"] if params.depth_noise is None else params.depth_noise
        self.dropout = profile["dropout"] if params.dropout is None else params.dropout
        self.tilt_deg = profile["tilt_deg"] if params.tilt_deg is None else params.tilt_deg
        self.camera_name = "gaitstack_rgbd"
        self.tilt = (0.0, 0.0)  # (pitch, roll) offsets of this run [deg]
        self._renderer: OffscreenRGBD | None = None
        self._camera_id = -1
        self._rng = np.random.default_rng(0)

    def attach(self, spec: mujoco.MjSpec, robot: RobotDescription, rng: np.random.Generator) -> None:
        p = self.params
        body_name = p.mount_body or robot.config.base_body
        body = spec.body(body_name)
        if body is None:
            names = [b.name for b in spec.bodies if b.name]
            raise GaitstackError(
                f"mount body '{body_name}' is not in robot '{robot.name}'",
                where="sensors.params.mount_body",
                choices=names,
                got=body_name,
            )
        self._rng = rng
        self.tilt = tuple(float(v) for v in rng.uniform(-self.tilt_deg, self.tilt_deg, size=2))  # type: ignore[assignment]
        self.camera_name = f"gaitstack_rgbd_{len(spec.cameras)}"
        body.add_camera(
            name=self.camera_name,
            pos=list(p.mount_position),
            quat=list(camera_quaternion(p.pitch + self.tilt[0], self.tilt[1])),
            fovy=p.fov_y,
        )
        spec.visual.global_.offwidth = max(spec.visual.global_.offwidth, p.width)
        spec.visual.global_.offheight = max(spec.visual.global_.offheight, p.height)

    def reset(self, world: World) -> None:
        camera_id = mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_CAMERA, self.camera_name)
        if camera_id < 0:
            raise GaitstackError("the camera was not attached before the world compiled", where="sensors")
        self._camera_id = camera_id
        if self._renderer is None:
            self._renderer = OffscreenRGBD(world.model, camera_id, self.params.width, self.params.height)

    def read(self, world: World, data: mujoco.MjData) -> SensorReading:
        assert self._renderer is not None, "reset() first"
        frame = self._renderer.render(data)
        depth = noisy_depth(frame["depth"], self.depth_noise, self.dropout, self._rng)
        base = data.xpos[world.indices.base_body]
        eye = data.cam_xpos[self._camera_id]
        return {
            "rgb": frame["rgb"],
            "depth": depth,
            "labels": frame["labels"],
            "t": np.array(data.time),
            # the nominal mount, as the robot's kinematics know it (the tilt error stays unknown)
            "camera_height": np.array(eye[2] - world.ground_height(float(base[0]), float(base[1]))),
            "pitch_deg": np.array(self.params.pitch),
            "fov_y_deg": np.array(self.params.fov_y),
        }

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def metrics(self) -> dict[str, Any]:
        return {"tilt_deg": list(self.tilt), "depth_noise": self.depth_noise, "dropout": self.dropout}


def noisy_depth(depth: np.ndarray, depth_noise: float, dropout: float, rng: np.random.Generator) -> np.ndarray:
    """(H, W) float32: ``d (1 + depth_noise n)`` with n ~ N(0, 1) per pixel, and a ``dropout`` share of
    pixels set to 0 m (no return). The camera's noise model, for data sets rendered outside a run."""
    out = depth.astype(np.float32, copy=True)
    if depth_noise > 0:
        out *= (1.0 + depth_noise * rng.standard_normal(out.shape)).astype(np.float32)
    if dropout > 0:
        out[rng.random(out.shape) < dropout] = 0.0
    return out


def camera_quaternion(pitch_deg: float, roll_deg: float = 0.0) -> np.ndarray:
    """(w, x, y, z) of a camera looking along the body's +x axis, pitched down by ``pitch_deg`` and
    rolled by ``roll_deg`` about its optical axis. Camera axes: -z forward, +y up, +x right."""
    from scipy.spatial.transform import Rotation

    # camera frame in body frame at zero pitch: x_cam = -y_body, y_cam = z_body, z_cam = -x_body
    base = Rotation.from_matrix(np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]))
    pitched = Rotation.from_euler("y", pitch_deg, degrees=True) * base  # pitch down about body +y
    rotation = pitched * Rotation.from_euler("z", roll_deg, degrees=True)
    x, y, z, w = rotation.as_quat()
    return np.array([w, x, y, z])
