"""``primitive``: run a trained gait primitive from the gait library as a controller.

Each tick: the observation is built from the sensed :class:`~gaitstack.types.RobotState` exactly as
in training (:func:`~.observation.build_observation`; the reward machine, if the primitive has one,
is stepped with the foot contacts like the training environment does), the ONNX policy maps it to
an action a in [-1, 1]^n, and the joint command is ``q = q_default + s a`` with the primitive's PD
gains. The run's control period must be the primitive's (``env.control_dt``).
A primitive trained with heading hold (primitive.json ``heading.gain`` > 0) gets the same heading
correction in its yaw-rate command (:func:`~.observation.observed_command`), the commanded heading
starting at the robot's heading when the controller is reset.

Reference-trained (imitation) primitives replay their reference cycle (``reference.npz`` in the
library entry): a phase clock starts at 0 when the controller is reset and advances every tick at
the rate the training used, ``clip((vx_d / v_ref) ** cadence_exponent, *rate_range)``, and its
stride law (the reference's excursions scaled by ``clip((vx_d / v_ref) ** stride_exponent, ...)``); the
observation is the ``imitation`` layout (commands vx and yaw rate, q, qdot, previous action, base
angular velocity, base quaternion, phase) and the target is ``q_ref(phase) + s a``, the same order
of operations as :meth:`~.locomotion_batch.LocomotionBatch.step`. ``signals`` records the phase.
"""

from __future__ import annotations

import numpy as np
from gaitstack import ControlContext, Controller, GaitstackError, JointCommand, Params, RobotState, VelocityCommand
from pydantic import Field

from gaitstack_primitives.gait_library import find_primitive
from gaitstack_primitives.observation import ObservationSpec, build_imitation_observation
from gaitstack_primitives.reference_speed_law import scaled_reference, speed_law, stride_mask
from gaitstack_primitives.run_observation import RunObservation


class PrimitiveParams(Params):
    name: str = Field(..., description="gait-library entry (e.g. aliengo-trot) or a primitive folder")
    handover_s: float | None = Field(
        None,
        ge=0,
        description="taking over from an imitation primitive on the same cycle (a scheduler's switch): seconds over "
        "which the reference moves from the previous primitive's to this one's (smoothstep; 0: at once; unset: one "
        "reference cycle)",
    )


class PrimitiveController(Controller):
    def __init__(self, params: PrimitiveParams) -> None:
        self.p = params

    def reset(self, context: ControlContext, state: RobotState) -> None:
        from gaitstack_primitives.policy_export import OnnxPolicy

        prim = find_primitive(self.p.name)
        meta = prim.meta
        robot = context.robot
        act = meta["action"]
        if meta["robot"] != robot.name or list(act["joint_names"]) != list(robot.joint_names):
            raise GaitstackError(
                f"primitive '{prim.name}' was trained for robot '{meta['robot']}' ({len(act['joint_names'])} joints), "
                f"this run's robot is '{robot.name}' ({robot.n_joints} joints): observation and action do not match",
                where="controller.params.name",
                fix=f"Use a primitive trained for '{robot.name}', or set robot.name = \"{meta['robot']}\"",
            )
        if meta.get("latent"):
            raise GaitstackError(
                f"'{prim.name}' is a latent-action policy (tvae-latent-ppo): its actions drive a TVAE's decoders, "
                "not joint targets",
                where="controller.name",
                fix='Play it with controller name = "latent-policy" (gaitstack-tvae)',
            )
        self.spec = ObservationSpec.from_meta(meta)
        self.policy = OnnxPolicy(prim.onnx_path)
        if self.policy.obs_size != self.spec.size:
            raise GaitstackError(
                f"primitive '{prim.name}': policy.onnx takes {self.policy.obs_size} inputs, "
                f"primitive.json describes {self.spec.size}",
                where=str(prim.folder),
            )
        self.reference = None
        if self.spec.phase:
            self._load_reference(prim)
        if abs(context.control_dt - meta["control_dt"]) > 1e-9:
            raise GaitstackError(
                f"primitive '{prim.name}' acts every {meta['control_dt']} s, the run's control_dt is "
                f"{context.control_dt} s",
                where="run.control_dt",
                fix=f"Set run.control_dt = {meta['control_dt']} (and physics_dt = {meta['physics_dt']})",
            )
        self.q_default = np.asarray(act["q_default"])
        self.scale = float(act["scale"])
        self.kp, self.kd = np.asarray(act["kp"]), np.asarray(act["kd"])
        self.vrm = None
        if meta.get("reward_machine"):
            from gaitstack_reward_machines.reward_machine import VectorRewardMachine

            from gaitstack_primitives.locomotion_batch import load_machine

            rm = meta["reward_machine"]
            self.vrm = VectorRewardMachine(
                load_machine(rm["name"], robot),
                1,
                min_dwell=rm["min_dwell"],
                mode=rm["mode"],
                bonus=rm["bonus"],
                gamma=rm["gamma"],
            )
        self.control_dt = context.control_dt
        self.obs = RunObservation(meta, self.spec, context.world, state, context.control_dt)

    def _load_reference(self, prim) -> None:
        info = prim.meta.get("reference")
        path = prim.folder / info["file"] if info else None
        if path is None or not path.is_file():
            raise GaitstackError(
                f"primitive '{prim.name}' tracks a reference motion but its folder has no "
                f"{info['file'] if info else 'reference entry in primitive.json'}",
                where=str(prim.folder),
                fix="Promote it again with `gaitstack primitives add RUN`",
            )
        with np.load(path, allow_pickle=False) as z:
            self.reference = np.asarray(z["q"], dtype=float)  # (K, n) on the control grid
        self.reference_mean = self.reference.mean(axis=0)  # (n,) the stride law scales about it
        self.stride_mask = stride_mask(prim.meta["action"]["joint_names"], info.get("stride_joints", []))
        self.ref_info = info
        self.phase_s = 0.0
        self._handover: tuple[np.ndarray, np.ndarray, float] | None = None  # (reference, its mean, seconds in)

    def _phase_rate(self, vx: float) -> float:
        info = self.ref_info
        return float(speed_law(vx, info["speed"], info["cadence_exponent"], tuple(info["rate_range"])))

    def _stride(self, vx: float) -> float:
        """The training's stride law; 1 for primitives trained without one."""
        info = self.ref_info
        exponent = info.get("stride_exponent", 0.0)
        return float(speed_law(vx, info["speed"], exponent, tuple(info.get("stride_range", (1.0, 1.0)))))

    def _reference_index(self) -> int:
        period, k = self.ref_info["period_s"], len(self.reference)
        return int(np.floor(np.mod(self.phase_s, period) / period * k)) % k

    def _compute_imitation(self, state: RobotState, command: VelocityCommand) -> JointCommand:
        cmd = self.obs.command(state, command)
        phase = np.array([2.0 * np.pi * np.mod(self.phase_s, self.ref_info["period_s"]) / self.ref_info["period_s"]])
        obs = build_imitation_observation(
            state.q[None, :],
            self.q_default,
            state.qd[None, :],
            state.base_ang_vel[None],
            state.base_quat[None],
            self.obs.a1,
            cmd,
            phase,
            heading_frame=self.spec.quat_frame == "heading",
        )
        a = np.clip(self.policy(obs)[0].astype(float), -1.0, 1.0)
        self.obs.act(a)
        self.phase_s += self.control_dt * self._phase_rate(command.vx)
        stride, k = self._stride(command.vx), self._reference_index()
        q_ref = self._reference_q(self.reference, self.reference_mean, k, stride)
        if self._handover is not None:
            q_ref = self._handed_over(q_ref, k, stride)
        base = q_ref if self.ref_info["residual"] else self.q_default
        q = base + self.scale * a
        zeros = np.zeros_like(q)
        return JointCommand(q, zeros, self.kp, self.kd, zeros)

    def _reference_q(self, reference: np.ndarray, mean: np.ndarray, k: int, stride: float) -> np.ndarray:
        """Row ``k`` of a reference (K, n) under the stride law (its excursions about ``mean`` scaled)."""
        q = reference[k]
        return q if stride == 1.0 else scaled_reference(q, mean, stride, self.stride_mask)

    def _handed_over(self, q_ref: np.ndarray, k: int, stride: float) -> np.ndarray:
        """The reference during a handover: the previous primitive's at this phase blended into ``q_ref``."""
        assert self._handover is not None
        reference, mean, elapsed = self._handover
        elapsed += self.control_dt
        s = min(elapsed / self._handover_s, 1.0)
        w = 3.0 * s * s - 2.0 * s * s * s
        self._handover = None if s >= 1.0 else (reference, mean, elapsed)
        return (1.0 - w) * self._reference_q(reference, mean, k, stride) + w * q_ref

    def compute(self, state: RobotState, command: VelocityCommand) -> JointCommand:
        if self.reference is not None:
            return self._compute_imitation(state, command)
        if not self.obs.first and self.vrm is not None:
            self.vrm.step(state.foot_contact[None, :])
        obs = self.obs.locomotion(state, command, self.vrm.observation() if self.vrm is not None else None)
        a = np.clip(self.policy(obs)[0].astype(float), -1.0, 1.0)
        self.obs.act(a)
        q = self.q_default + self.scale * a
        zeros = np.zeros_like(q)
        return JointCommand(q, zeros, self.kp, self.kd, zeros)

    def takeover(self, previous: Controller, context: ControlContext, state: RobotState) -> None:
        """Take over from ``previous`` mid-motion (a gait scheduler's switch): reset, then, where both are imitation
        primitives on the same cycle (equal period and samples: derivations of one clip, e.g. the walk and the walk
        retargeted crouched), carry the phase clock and the previous actions on instead of restarting at phase 0.
        A restart puts the legs' targets at the cycle's start wherever the stride is (humanoid22 walk -> crouch
        before the fire scene's passage: a fall 1.6 s after the switch, tilted 62 deg); with the phase carried on
        but the crouch's reference at once, the pelvis sank from 0.85 to 0.6 m within 0.4 s. So the reference moves
        from the previous one's to this one's over ``handover_s`` (``w = 3 s^2 - 2 s^3``, ``s = t / handover_s``;
        by default one cycle), as the training's reference curriculum moved it.

        From any primitive the commanded heading of heading hold carries over too (it is the task's, not the gait's):
        restarted at the robot's heading at the switch, the crouch held whatever yaw the walk had drifted to."""
        self.reset(context, state)
        if isinstance(previous, PrimitiveController):
            self.obs.heading, self.obs.first = previous.obs.heading, previous.obs.first
        if not (isinstance(previous, PrimitiveController) and self.same_cycle(previous)):
            return
        self.phase_s = float(np.mod(previous.phase_s, self.ref_info["period_s"]))
        self.obs.a1, self.obs.a2 = previous.obs.a1.copy(), previous.obs.a2.copy()
        if self._handover_s > 0:
            self._handover = (previous.reference, previous.reference_mean, 0.0)

    def same_cycle(self, other: PrimitiveController) -> bool:
        """Whether ``other`` replays a reference cycle of this one's period and samples (phase carries over; both
        were reset for the run's robot, so their joints match)."""
        if self.reference is None or getattr(other, "reference", None) is None:
            return False
        mine, theirs = self.ref_info, other.ref_info
        return abs(mine["period_s"] - theirs["period_s"]) < 1e-6 and mine["samples"] == theirs["samples"]

    @property
    def _handover_s(self) -> float:
        return self.ref_info["period_s"] if self.p.handover_s is None else self.p.handover_s

    def signals(self) -> dict:
        out = {"action": self.obs.a1[0].copy()}  # the action just taken
        if self.reference is not None:
            out["phase"] = float(np.mod(self.phase_s, self.ref_info["period_s"]) / self.ref_info["period_s"])
            out["reference_q"] = self.reference[self._reference_index()].copy()
        if self.vrm is not None:
            out["machine_state"] = int(self.vrm.s.state[0])
        return out
