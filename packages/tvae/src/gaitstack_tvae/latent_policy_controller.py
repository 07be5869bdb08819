"""Controller ``latent-policy``: a latent-action policy (``tvae-latent-ppo``) in the ordinary run loop.

Each tick, as in training (:mod:`gaitstack_tvae.latent_action_batch`): the locomotion observation of the
sensed state (:func:`gaitstack_primitives.observation.build_observation`) with the gait, gait clock and
gait-hold blocks appended; the ONNX policy's action a = (z, a_aux, logit); the gait decided from the logit
every 1 / gait_hz s (pinned for a fixed-gait policy); the gait's decoder (copied into the library entry)
turns z into torques, applied as

    tau = tau_dec(z) + kp (q_pose - q + aux_scale a_aux) - kd qdot

A student (``tvae-student``'s folder) replaces the policy: its inputs are the observation's non-privileged
columns, the ``depth-rays`` and ``terrain-lidar`` sensors' latest readings (manifest ``[[sensors]]`` with ids
``depth_sensor`` and ``lidar_sensor``) and its GRU state, carried from tick to tick.

``signals`` records the gait, the latent and the decoded torques.
"""

from __future__ import annotations

import numpy as np
from gaitstack import ControlContext, Controller, GaitstackError, JointCommand, Params, RobotState, VelocityCommand
from pydantic import Field

from gaitstack_tvae.latent_action import LatentActionMap, LatentActionParams
from gaitstack_tvae.onnx_session import onnx_session


class LatentPolicyParams(Params):
    name: str = Field(
        ..., description="library entry written by tvae-latent-ppo (e.g. a1-latent-adaptive) or its folder"
    )
    depth_sensor: str = Field("depth", description="a student's depth-rays sensor id ([[sensors]] id)")
    lidar_sensor: str = Field("lidar", description="a student's terrain-lidar sensor id ([[sensors]] id)")


class LatentPolicyController(Controller):
    def __init__(self, params: LatentPolicyParams) -> None:
        self.p = params

    def reset(self, context: ControlContext, state: RobotState) -> None:
        from gaitstack_primitives.gait_library import find_primitive
        from gaitstack_primitives.observation import ObservationSpec
        from gaitstack_primitives.policy_export import OnnxPolicy
        from gaitstack_primitives.run_observation import RunObservation

        prim = find_primitive(self.p.name)
        meta, robot = prim.meta, context.robot
        info = meta.get("latent")
        if info is None:
            raise GaitstackError(
                f"'{prim.name}' is a joint-target primitive, not a latent-action policy (no 'latent' in primitive.json)",
                where="controller.params.name",
                fix='Play it with controller name = "primitive"',
            )
        if meta["robot"] != robot.name:
            raise GaitstackError(
                f"latent policy '{prim.name}' was trained for robot '{meta['robot']}', this run's robot is '{robot.name}'",
                where="controller.params.name",
                fix=f"Set robot.name = \"{meta['robot']}\", or train a policy for '{robot.name}'",
            )
        if abs(context.control_dt - meta["control_dt"]) > 1e-9:
            raise GaitstackError(
                f"latent policy '{prim.name}' acts every {meta['control_dt']} s, the run's control_dt is "
                f"{context.control_dt} s",
                where="run.control_dt",
                fix=f"Set run.control_dt = {meta['control_dt']} (and physics_dt = {meta['physics_dt']})",
            )
        self.student = meta.get("student")
        params = LatentActionParams.from_record(info)
        self.map = LatentActionMap(params, robot, context.control_dt, 1, "controller.params.name", folder=prim.folder)
        self.spec = ObservationSpec.from_meta(meta, action_dim=self.map.size, extra=LatentActionMap.EXTRA_BLOCKS)
        if self.student is not None:  # a DAgger student (tvae-student): onboard sensors, a GRU
            self._reset_student(prim.folder, context)
        else:
            self.policy = OnnxPolicy(prim.onnx_path)
            if self.policy.obs_size != self.spec.size:
                raise GaitstackError(
                    f"latent policy '{prim.name}': policy.onnx takes {self.policy.obs_size} inputs, its primitive.json "
                    f"describes {self.spec.size}",
                    where=str(prim.folder),
                )
        # a student's inputs leave the height scan out: its block is zeros
        self.obs = RunObservation(
            meta, self.spec, context.world, state, context.control_dt, see_height_scan=self.student is None
        )
        self.steps = np.zeros(1, dtype=np.int64)
        self.kp, self.kd = np.full(robot.n_joints, self.map.kp), np.full(robot.n_joints, self.map.kd)
        self.zeros = np.zeros(robot.n_joints)

    def _reset_student(self, folder, context: ControlContext) -> None:
        record = self.student
        self.session = onnx_session(folder / "student.onnx")
        self.columns = np.asarray(record["proprio_columns"], dtype=np.int64)
        self.h = np.zeros((1, 1, int(record["hidden"])), np.float32)
        self.sensor_ids = (self.p.depth_sensor, self.p.lidar_sensor)
        self.depth_size = int(record["depth"]["rows"]) * int(record["depth"]["cols"])
        self.lidar_size = int(record["lidar"]["bins"])
        self.context = context

    def _student_inputs(self) -> tuple[np.ndarray, np.ndarray]:
        sensors = self.context.sensors
        depth_id, lidar_id = self.sensor_ids
        missing = [i for i, key in ((depth_id, "depth"), (lidar_id, "heights")) if key not in sensors.get(i, {})]
        if missing:
            raise GaitstackError(
                f"the student reads sensors {depth_id!r} (depth-rays) and {lidar_id!r} (terrain-lidar); the run has "
                f"no such reading of {missing}",
                where="sensors",
                choices=sorted(sensors),
                fix=f'Add [[sensors]] name = "depth-rays", id = "{depth_id}" and [[sensors]] name = "terrain-lidar", '
                f'id = "{lidar_id}" with the student.json\'s depth and lidar parameters',
            )
        depth = np.asarray(sensors[depth_id]["depth"], np.float32).reshape(1, -1)
        lidar = np.asarray(sensors[lidar_id]["heights"], np.float32).reshape(1, -1)
        if depth.shape[1] != self.depth_size or lidar.shape[1] != self.lidar_size:
            raise GaitstackError(
                f"the student was trained on {self.depth_size} depth pixels and {self.lidar_size} lidar beams, the "
                f"sensors give {depth.shape[1]} and {lidar.shape[1]}",
                where="sensors",
                fix="Give the sensors the student.json's depth and lidar parameters",
            )
        return depth, lidar

    def compute(self, state: RobotState, command: VelocityCommand) -> JointCommand:
        obs = self.obs.locomotion(state, command)
        obs = np.concatenate([obs, self.map.observation(self.steps).astype(np.float32)], axis=1)
        if self.student is not None:
            depth, lidar = self._student_inputs()
            rows, cols = self.student["depth"]["rows"], self.student["depth"]["cols"]
            a, self.h = self.session.run(
                None,
                {
                    "proprio": obs[:, self.columns],
                    "depth": depth.reshape(1, rows, cols),
                    "lidar": lidar,
                    "h": self.h,
                },
            )
            a = np.clip(a.astype(float), -1.0, 1.0)
        else:
            a = np.clip(self.policy(obs).astype(float), -1.0, 1.0)
        self.map.targets(a, self.steps)  # decides the gait, decodes z
        self.obs.act(a)
        self.steps += 1
        n = self.map.n
        q = self.map.q_pose + self.map.p.aux_scale * a[0, self.map.latent : self.map.latent + n]
        return JointCommand(q, self.zeros, self.kp, self.kd, self.map.tau_dec[0].copy())

    def signals(self) -> dict:
        return {
            "gait": int(self.map.gait[0]),
            "latent": self.map.z[0].copy(),
            "tau_decoded": self.map.tau_dec[0].copy(),
        }
