"""The latent action: what a latent-action policy's output means, shared by training and the controller.

A policy action a (B, 16 + n + 1) in [-1, 1] is split into a latent action, an auxiliary action and a
gait logit:

    z     = latent_scale * a[:, :16]          the TVAE's latent (its prior is N(0, I))
    a_aux = a[:, 16:16 + n]                   joint offsets, aux_scale [rad] per unit
    l     = a[:, -1]                          gait logit: sigmoid(l) > 0.5 (l > 0) selects the bound

and drives the joints through the frozen TVAE's gait decoder g_gait (ONNX, torques in N m) and a PD:

    tau = g_gait(z) + kp (q_pose - q + aux_scale a_aux) - kd qdot      (kp 80, kd 2, aux_scale 0.2)

which the world's PD servo actuators apply at every physics step as the target
``q_pose + aux_scale a_aux`` with the feed-forward ``g_gait(z)`` (ctrl = target + tau_ff / kp). The gait
is decided at ``gait_hz`` (2 Hz: every 25 control steps at 50 Hz, counted from the episode's start) and
held in between, so that the logit cannot switch decoders faster than the method allows; a fixed-gait
baseline pins it (``gait_mode = "trot"`` or ``"bound"``: the same policy with the logit ignored).

The policy sees, besides the locomotion observation, the gait in force (0 trot, 1 bound), the sine and
cosine of a gait clock of ``clock_period`` and the share of the gait's hold that has passed.

The KL term keeps latent actions where the TVAE put its data: the KL of the latent action (a point,
the policy's action) to the TVAE's prior, ``KL = |z|^2 / 2`` (the prior's log-density up to a
constant), paid as the reward term ``latent_kl = -kl_weight |z|^2 / 2`` with the method's weight
2.5e-6. (The method does not say against which distribution; the prior is the one the TVAE was
regularised toward, and it needs no encoder pass per step.)
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Literal

import numpy as np
from gaitstack import GaitstackError, Params, RobotDescription
from pydantic import Field

from gaitstack_tvae.onnx_session import onnx_session

MODELS = Path(__file__).resolve().parent / "models"
GAITS = ("trot", "bound")  # logit 0 side, 1 side


class LatentActionParams(Params):
    model: str = Field(
        "",
        description="folder of a trained TVAE (`gaitstack tvae train`: decoder_<gait>.onnx, tvae.json); default the "
        "package's model for the robot (gaitstack_tvae/models/<robot>)",
    )
    gait_mode: Literal["adaptive", "trot", "bound"] = Field(
        "adaptive", description="adaptive: the logit picks the gait at gait_hz; trot / bound: pinned (baselines)"
    )
    latent_scale: float = Field(3.0, gt=0, description="z = latent_scale * a_z: a in [-1, 1] spans +-3 prior std")
    aux_scale: float = Field(0.2, ge=0, description="joint offset per unit auxiliary action [rad] (the method's 0.2)")
    kp: float | None = Field(None, gt=0, description="PD stiffness [N m/rad]; default the TVAE's torque law's (80)")
    kd: float | None = Field(None, ge=0, description="PD damping [N m s/rad]; default the TVAE's torque law's (2)")
    pose: str | None = Field(None, description="robot.toml pose of the PD; default the TVAE's torque law's (stand)")
    gait_hz: float = Field(2.0, gt=0, description="rate at which the logit may change the gait [Hz]")
    clock_period: float = Field(0.4, gt=0, description="period of the observed gait clock [s]")
    kl_weight: float = Field(2.5e-6, ge=0, description="weight of the latent KL term (the method's 2.5e-6)")

    @classmethod
    def from_record(cls, record: dict, model: str = "") -> LatentActionParams:
        """The map a trained policy's primitive.json records (its ``latent`` section, :meth:`LatentActionMap.describe`)
        with the TVAE's decoders in ``model``."""
        keys = ("gait_mode", "latent_scale", "aux_scale", "kp", "kd", "pose", "gait_hz", "clock_period", "kl_weight")
        return cls(model=model, **{k: record[k] for k in keys if k in record})


def copy_tvae_files(source: Path, dest: Path, gaits) -> None:
    """The decoders of ``gaits`` and their record (tvae.json) from ``source`` into ``dest``: what a library entry of a
    latent policy (or its student) needs to drive the robot on its own."""
    import shutil

    for name in [*(f"decoder_{g}.onnx" for g in gaits), "tvae.json"]:
        shutil.copyfile(source / name, dest / name)


def tvae_folder(params: LatentActionParams, robot: str) -> Path:
    return Path(params.model) if params.model else MODELS / robot


class LatentActionMap:
    """Latent actions (module docstring) for a batch of B robots: gait decisions, decoded torques,
    actuator targets, the extra observation blocks and the KL term."""

    def __init__(
        self,
        params: LatentActionParams,
        robot: RobotDescription,
        control_dt: float,
        num_envs: int,
        where: str = "task.params.latent",
        folder: Path | None = None,
    ) -> None:
        self.p = params
        folder = folder or tvae_folder(params, robot.name)
        record_path = folder / "tvae.json"
        if not record_path.is_file():
            raise GaitstackError(
                f"'{folder}' holds no trained TVAE (no tvae.json)",
                where=f"{where}.model",
                fix="Train one with `gaitstack tvae train MANIFEST` and name its result folder",
            )
        record = json.loads(record_path.read_text())
        if record["robot"] != robot.name:
            raise GaitstackError(
                f"the TVAE in '{folder}' was trained for robot '{record['robot']}', this environment's robot is "
                f"'{robot.name}'",
                where=f"{where}.model",
                fix=f"Train a TVAE on a data set of '{robot.name}', or set robot.name = \"{record['robot']}\"",
            )
        needed = GAITS if params.gait_mode == "adaptive" else (params.gait_mode,)
        missing = [g for g in needed if g not in record["gaits"]]
        if missing:
            raise GaitstackError(
                f"gait mode '{params.gait_mode}' needs a decoder for {missing}; the TVAE in '{folder}' has decoders "
                f"for {record['gaits']} only",
                where=f"{where}.gait_mode",
                choices=["adaptive", *record["gaits"]] if set(GAITS) <= set(record["gaits"]) else record["gaits"],
                fix="Pin a gait the TVAE has, or train the TVAE on a data set with both gaits",
            )
        self.folder, self.record = folder, record
        self.decoders = {g: onnx_session(folder / f"decoder_{g}.onnx") for g in needed}
        first = next(iter(self.decoders.values()))
        self.latent = int(first.get_inputs()[0].shape[1])
        law = record.get("law") or {"kp": 80.0, "kd": 2.0, "pose": "stand"}
        self.kp = float(params.kp if params.kp is not None else law["kp"])
        self.kd = float(params.kd if params.kd is not None else law["kd"])
        self.pose_name = params.pose or law["pose"]
        self.q_pose = robot.pose(self.pose_name)
        self.n = robot.n_joints
        self.size = self.latent + self.n + 1
        ratio = 1.0 / (params.gait_hz * control_dt)
        if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise GaitstackError(
                f"a gait decision every 1 / {params.gait_hz} s is not a whole number of control periods of "
                f"{control_dt} s",
                where=f"{where}.gait_hz",
                fix=f"Pick gait_hz so that 1 / (gait_hz * {control_dt}) is whole (e.g. 2 at 50 Hz control)",
            )
        self.decision_every = int(round(ratio))
        self.control_dt = control_dt
        self.fixed = None if params.gait_mode == "adaptive" else GAITS.index(params.gait_mode)
        self.gait = np.full(num_envs, self.fixed or 0, dtype=np.int64)  # (B,) 0 trot, 1 bound
        self.z = np.zeros((num_envs, self.latent))
        self.tau_dec = np.zeros((num_envs, self.n))

    # the blocks appended to the observation (name, size)
    EXTRA_BLOCKS = (("gait", 1), ("gait_clock", 2), ("gait_hold", 1))

    def reset(self, index: np.ndarray) -> None:
        self.gait[index] = self.fixed or 0
        self.z[index] = 0.0
        self.tau_dec[index] = 0.0

    def decode(self, z: np.ndarray, gait: np.ndarray) -> np.ndarray:
        """(B, n) torques [N m] of latents z (B, latent) under each robot's gait decoder (B,)."""
        out = np.zeros((len(z), self.n))
        for g, session in self.decoders.items():
            rows = np.flatnonzero(gait == GAITS.index(g))
            if len(rows):
                out[rows] = session.run(None, {"z": z[rows].astype(np.float32)})[0]
        return out

    def targets(self, a: np.ndarray, steps: np.ndarray) -> np.ndarray:
        """(B, n) actuator ctrl of actions a (B, size) at episode steps (B,) (before this step): decides the
        gait where a decision falls due, decodes, and returns ``q_pose + aux_scale a_aux + tau_dec / kp``."""
        z = self.p.latent_scale * a[:, : self.latent]
        aux = a[:, self.latent : self.latent + self.n]
        if self.fixed is None:
            due = steps % self.decision_every == 0
            self.gait[due] = (a[due, -1] > 0.0).astype(np.int64)
        self.z[:] = z
        self.tau_dec[:] = self.decode(z, self.gait)
        return self.q_pose + self.p.aux_scale * aux + self.tau_dec / self.kp

    def observation(self, steps: np.ndarray) -> np.ndarray:
        """(B, 4): the gait in force, sin and cos of the gait clock, the share of the gait's hold passed,
        at episode steps (B,) (after the last step)."""
        phase = 2.0 * np.pi * steps * self.control_dt / self.p.clock_period
        hold = np.mod(steps, self.decision_every) / self.decision_every
        return np.stack([self.gait.astype(float), np.sin(phase), np.cos(phase), hold], axis=1)

    def kl(self) -> np.ndarray:
        """(B,) KL of the last latent actions to the TVAE prior, |z|^2 / 2."""
        return 0.5 * np.sum(self.z * self.z, axis=1)

    def describe(self) -> dict:
        """What a controller needs to replay the map (primitive.json's ``latent``)."""
        return {
            "tvae": str(self.folder),
            "latent": self.latent,
            "gaits": list(self.decoders),
            "gait_mode": self.p.gait_mode,
            "latent_scale": self.p.latent_scale,
            "aux_scale": self.p.aux_scale,
            "kp": self.kp,
            "kd": self.kd,
            "pose": self.pose_name,
            "gait_hz": self.p.gait_hz,
            "clock_period": self.p.clock_period,
            "kl_weight": self.p.kl_weight,
            "decoders": {g: f"decoder_{g}.onnx" for g in self.decoders},
        }
