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
        from gaitstack_primitives.primitive_controller import scan_points_of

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
        params = LatentActionParams(
            gait_mode=info["gait_mode"],
            latent_scale=info["latent_scale"],
            aux_scale=info["aux_scale"],
            kp=info["kp"],
            kd=info["kd"],
            pose=info["pose"],
            gait_hz=info["gait_hz"],
            clock_period=info["clock_period"],
        )
        self.map = LatentActionMap(params, robot, context.control_dt, 1, "controller.params.name", folder=prim.folder)
        obs = meta["observation"]
        self.scan = scan_points_of(meta)
        self.spec = ObservationSpec(
            obs["n_joints"],
            obs["machine_states"],
            obs["phase"],
            obs.get("layout", "locomotion"),
            action_dim=self.map.size,
            extra=LatentActionMap.EXTRA_BLOCKS,
            height_scan=0 if self.scan is None else len(self.scan),
        )
        if self.student is not None:  # a DAgger student (tvae-student): onboard sensors, a GRU
            self._reset_student(prim.folder, context)
        else:
            self.policy = OnnxPolicy(prim.onnx_path)
            expected = self.spec.size
            if self.policy.obs_size != expected:
                raise GaitstackError(
                    f"latent policy '{prim.name}': policy.onnx takes {self.policy.obs_size} inputs, its primitive.json "
                    f"describes {expected}",
                    where=str(prim.folder),
                )
        self.q_default = np.asarray(meta["action"]["q_default"])
        m = self.map.size
        self.a1, self.a2 = np.zeros((1, m)), np.zeros((1, m))
        self.world = context.world
        self.steps = np.zeros(1, dtype=np.int64)
        self.kp, self.kd = np.full(robot.n_joints, self.map.kp), np.full(robot.n_joints, self.map.kd)
        self.zeros = np.zeros(robot.n_joints)
        heading = meta.get("heading") or {}
        self.heading_gain = float(heading.get("gain", 0.0))
        self.heading_limit = float(heading.get("rate_limit", 1.0))
        self.heading = float(state.rpy[2])
        self.control_dt = context.control_dt

    def _reset_student(self, folder, context: ControlContext) -> None:
        from gaitstack_tvae.student_dagger import _session_of

        record = self.student
        self.session = _session_of(folder / "student.onnx")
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
        from gaitstack_primitives.observation import build_observation, height_scan, observed_command

        if self.steps[0] > 0:
            self.heading += command.yaw_rate * self.control_dt
        cmd = observed_command(
            np.array([[command.vx, command.vy, command.yaw_rate]]),
            np.array([self.heading - state.rpy[2]]),
            self.heading_gain,
            self.heading_limit,
        )

        x, y, z = state.base_pos
        height = np.array([z - self.world.ground_height(float(x), float(y))])
        obs = build_observation(
            self.spec,
            state.q[None, :],
            self.q_default,
            state.qd[None, :],
            height,
            state.rotation[None],
            state.base_lin_vel[None],
            state.base_ang_vel[None],
            self.a1,
            self.a2,
            cmd,
            height_scan=None
            if self.scan is None
            else np.zeros((1, len(self.scan)))  # a student does not see it (the columns leave it out)
            if self.student is not None
            else height_scan(self.world, state.base_pos[None], np.array([state.rpy[2]]), self.scan),
        )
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
        self.a2, self.a1 = self.a1, a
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
