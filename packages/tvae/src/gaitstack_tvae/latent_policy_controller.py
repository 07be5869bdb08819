"""Controller ``latent-policy``: a latent-action policy (``tvae-latent-ppo``) in the ordinary run loop.

Each tick, as in training (:mod:`gaitstack_tvae.latent_action_batch`): the locomotion observation of the
sensed state (:func:`gaitstack_primitives.observation.build_observation`) with the gait, gait clock and
gait-hold blocks appended; the ONNX policy's action a = (z, a_aux, logit); the gait decided from the logit
every 1 / gait_hz s (pinned for a fixed-gait policy); the gait's decoder (copied into the library entry)
turns z into torques, applied as

    tau = tau_dec(z) + kp (q_pose - q + aux_scale a_aux) - kd qdot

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
            else height_scan(self.world, state.base_pos[None], np.array([state.rpy[2]]), self.scan),
        )
        obs = np.concatenate([obs, self.map.observation(self.steps).astype(np.float32)], axis=1)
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
