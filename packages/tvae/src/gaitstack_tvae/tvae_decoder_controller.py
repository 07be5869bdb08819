"""Controller ``tvae-decoder``: a trained TVAE drives the robot in closed loop, no policy.

At the data set's frame rate (50 Hz; a control period dividing the frames' holds the torque between) the
controller builds the proprioceptive frame
the data set's frames are (``robot_lift``: joint angles, the base's velocity and angular velocity in
its frame, gravity in its frame, the gait clock ``2 pi (t / period + phase0)``), encodes the last three
frames to mu (``encoder.onnx``, the normaliser and the mask of unexcited channels inside) and decodes
the gait's torques (``decoder_<gait>.onnx``), applied with a joint PD toward the robot's ``pose``:

    tau = tau_dec(mu(window)) + kp (q_pose - q) - kd qdot      (kp 80, kd 2: the latent policy's law with
                                                                 no auxiliary action)
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from gaitstack import ControlContext, Controller, GaitstackError, JointCommand, Params, RobotState, VelocityCommand
from pydantic import Field

from gaitstack_tvae.onnx_session import onnx_session
from gaitstack_tvae.robot_lift import PROPRIO

MODELS = Path(__file__).resolve().parent / "models"


class TVAEDecoderParams(Params):
    model: str = Field(
        "",
        description="folder of a trained TVAE (`gaitstack tvae train`: encoder.onnx, decoder_<gait>.onnx, tvae.json); "
        "default the package's model for the robot (gaitstack_tvae/models/<robot>)",
    )
    gait: str = Field("trot", description="whose decoder drives the robot")
    period: float = Field(0.4, gt=0.0, description="gait clock period [s]")
    phase0: float = Field(0.0, description="gait clock at t = 0 [cycles]")
    kp: float | None = Field(
        None, ge=0.0, description="PD stiffness toward the pose [N m/rad]; default the model's torque law's"
    )
    kd: float | None = Field(None, ge=0.0, description="PD damping [N m s/rad]; default the model's torque law's")
    pose: str | None = Field(None, description="robot.toml pose the PD holds; default the model's torque law's")


class TVAEDecoderController(Controller):
    def __init__(self, params: TVAEDecoderParams) -> None:
        self.p = params
        self._loaded: str | None = None

    def _load(self, robot: str) -> None:
        params = self.p
        folder = Path(params.model) if params.model else MODELS / robot
        record_path = folder / "tvae.json"
        if not record_path.is_file():
            raise GaitstackError(
                f"'{folder}' holds no trained TVAE (no tvae.json)",
                where="controller.params.model",
                fix="Train one with `gaitstack tvae train MANIFEST` and name its result folder",
            )
        self.record = json.loads(record_path.read_text())
        if params.gait not in self.record["gaits"]:
            raise GaitstackError(
                f"the TVAE in '{folder}' has no decoder for gait '{params.gait}'",
                where="controller.params.gait",
                choices=self.record["gaits"],
                got=params.gait,
            )
        self.encoder = onnx_session(folder / "encoder.onnx")
        self.decoder = onnx_session(folder / f"decoder_{params.gait}.onnx")
        self.frames = np.zeros((1, 3, PROPRIO), np.float32)
        self._loaded = str(folder)

    def reset(self, context: ControlContext, state: RobotState) -> None:
        robot = context.robot
        self._load(robot.name)
        if self.record["robot"] != robot.name:
            raise GaitstackError(
                f"the TVAE in '{self._loaded}' was trained for robot '{self.record['robot']}', not '{robot.name}'",
                where="controller.params.model",
                fix="Train one on a data set of this robot, or name that robot in the manifest",
            )
        frame_dt = float(self.record.get("frame_dt", 0.02))
        ratio = frame_dt / context.control_dt
        if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise GaitstackError(
                f"the TVAE's frames are {frame_dt} s apart; the run's control period {context.control_dt} s does "
                "not divide that",
                where="run.control_dt",
                fix=f"Set run.control_dt = {frame_dt} (or {frame_dt} / k)",
            )
        self.ticks_per_frame = round(ratio)  # a new frame (and torque) every this many ticks, held between
        self.tick = 0
        law = self.record.get("law") or {"kp": 80.0, "kd": 2.0, "pose": "stand"}
        self.pose = robot.pose(self.p.pose or law["pose"])
        self.kp = np.full(robot.n_joints, law["kp"] if self.p.kp is None else self.p.kp)
        self.kd = np.full(robot.n_joints, law["kd"] if self.p.kd is None else self.p.kd)
        self.zeros = np.zeros(robot.n_joints)
        frame = self._frame(state)
        self.frames[0, :] = frame  # the window starts filled with the first frame
        self._tau = np.zeros(robot.n_joints)

    def _frame(self, state: RobotState) -> np.ndarray:
        rot = state.rotation
        phase = 2.0 * np.pi * (state.t / self.p.period + self.p.phase0)
        return np.concatenate(
            [
                state.q,
                rot.T @ state.base_lin_vel,
                state.base_ang_vel,
                rot.T @ np.array([0.0, 0.0, -1.0]),
                [np.sin(phase), np.cos(phase)],
            ]
        ).astype(np.float32)

    def compute(self, state: RobotState, command: VelocityCommand) -> JointCommand:
        if self.tick % self.ticks_per_frame == 0:
            self.frames[0, :-1] = self.frames[0, 1:]
            self.frames[0, -1] = self._frame(state)
            mu = self.encoder.run(None, {"window": self.frames})[0]
            self._tau = self.decoder.run(None, {"z": mu})[0][0].astype(float)
        self.tick += 1
        return JointCommand(self.pose, self.zeros, self.kp, self.kd, self._tau)

    def signals(self) -> dict:
        return {"tau_decoded": self._tau.copy()}
