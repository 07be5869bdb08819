"""``convex-mpc``: convex MPC on the single-rigid-body model with an open-loop gait generator.

Per control tick (``control_dt``, the leg rate):

1. the gait generator advances and classifies every leg (swing, stance, early contact, lost contact);
2. every ``mpc_period`` seconds the QP (:mod:`gaitstack_mpc.qp_solvers`) is solved over ``horizon``
   steps of ``mpc_dt`` for the ground reaction forces, from the reference integrated from the velocity
   command; failures fall back to the previous forces (or weight sharing) and are counted;
3. stance legs: ``tau = -J_i^T f_i`` (f_i the force on the body; the leg pushes the ground with -f_i,
   which is the J^T R^T f of the MIT Cheetah papers written in world axes);
4. swing legs: foothold from :mod:`gaitstack_mpc.foothold_planner`, curve from
   :mod:`gaitstack_mpc.swing_trajectory`, Cartesian PD with feedforward
   ``tau = J_i^T [Kp (p_ref - p) + Kd (v_ref - v)] + J_i^T Lambda_i (a_ref - Jdot qdot) + (C qdot + G)_leg``.

Simplification, stated: the rigid body's position is the base origin and its inertia the composite
inertia of the whole robot at the stand pose (both from Pinocchio, computed once at reset).
"""

from __future__ import annotations

import time
from typing import Any, Literal

import numpy as np
from gaitstack import (
    ControlContext,
    Controller,
    GaitstackError,
    JointCommand,
    Params,
    RobotState,
    VelocityCommand,
    get_registry,
)
from pydantic import Field, field_validator, model_validator

from gaitstack_mpc.foothold_planner import plan_foothold
from gaitstack_mpc.gait_generator import GaitGenerator, LegState
from gaitstack_mpc.gait_table import GaitTable
from gaitstack_mpc.ground_plane import GroundPlane
from gaitstack_mpc.mpc_problem import MPCInstance, MPCWeights
from gaitstack_mpc.srb_dynamics import GRAVITY, N_STATE, yaw_rotation
from gaitstack_mpc.swing_trajectory import swing_point

DEFAULT_Q = (10.0, 10.0, 5.0, 60.0, 60.0, 100.0, 0.0, 0.0, 0.5, 50.0, 100.0, 1.0, 0.0)


def load_gait(name: str, where: str = "controller.params.gait") -> GaitTable:
    spec = get_registry().get("gaits", name, where=where)
    return spec.factory(spec.params())


class GaitChange(Params):
    time: float = Field(
        ..., ge=0, description="when to request the switch [s]; it takes effect at the end of the cycle"
    )
    gait: str = Field(..., description="registered gait name")


class ConvexMPCParams(Params):
    gait: str = Field("trot", description="registered gait (gaitstack components gaits)")
    gait_schedule: list[GaitChange] = Field(default_factory=list, description="gait switches while walking")
    horizon: int = Field(10, ge=2, le=40, description="MPC steps")
    mpc_dt: float = Field(0.025, gt=0, le=0.1, description="MPC step [s]")
    mpc_period: float = Field(0.01, gt=0, le=0.1, description="time between QP solves [s]")
    formulation: Literal["sparse", "condensed"] = Field("sparse", description="QP formulation")
    osqp_eps: float = Field(1e-4, gt=0, le=1e-2, description="OSQP absolute and relative tolerance")
    q_weights: tuple[float, ...] = Field(DEFAULT_Q, description="Q diagonal, state order [rpy, p, w, v, g]")
    r_weight: float = Field(4e-6, ge=0, description="R = r I on every force component")
    mu: float = Field(
        0.6,
        gt=0,
        le=3.0,
        description="friction coefficient of the force pyramid [-] (at most 3: no ground grips harder)",
    )
    f_min: float = Field(0.0, ge=0, description="minimum normal force of a stance foot [N]")
    f_max: float = Field(180.0, gt=0, description="maximum normal force of a stance foot [N]")
    body_height: float | None = Field(None, gt=0, description="base height reference [m]; default robot nominal")
    step_height: float = Field(0.08, ge=0, description="swing apex above the lift-off height [m]")
    swing_kp: tuple[float, float, float] = Field((500.0, 500.0, 500.0), description="swing Cartesian stiffness [N/m]")
    swing_kd: tuple[float, float, float] = Field((12.0, 12.0, 12.0), description="swing Cartesian damping [N s/m]")
    feedforward: bool = Field(True, description="swing feedforward J^T Lambda (a_ref - Jdot qdot) + C qdot + G")
    stance_gravity_compensation: bool = Field(
        True, description="add the stance leg's own C qdot + G to -J^T f (the MPC forces carry the whole mass)"
    )
    fallback_after: int = Field(
        2,
        ge=0,
        description="failed QP solves in a row after which the controller holds the robot.toml stand pose "
        "under joint PD with the weight shared on the feet, until a solve succeeds again (0: never; the "
        "last good forces are then reused, which lets a walking robot fall)",
    )
    max_position_error: float = Field(0.02, gt=0, description="clamp of the integrated xy reference [m]")
    max_yaw_error: float = Field(0.3, gt=0, description="clamp of the integrated yaw reference [rad]")

    @model_validator(mode="after")
    def _force_range(self) -> ConvexMPCParams:
        if self.f_min > self.f_max:
            raise ValueError(f"f_min ({self.f_min} N) must not exceed f_max ({self.f_max} N)")
        return self

    @field_validator("q_weights")
    @classmethod
    def _thirteen(cls, v: tuple[float, ...]) -> tuple[float, ...]:
        if len(v) != N_STATE or any(x < 0 for x in v):
            raise ValueError(f"q_weights needs {N_STATE} non-negative values, got {len(v)}")
        return v

    @field_validator("gait")
    @classmethod
    def _registered(cls, v: str) -> str:
        gaits = get_registry().specs("gaits")
        if v not in gaits:
            from gaitstack import nearest

            hint = nearest(v, gaits)
            raise ValueError(
                f"unknown gait '{v}'; registered: {', '.join(sorted(gaits))}"
                + (f"; did you mean '{hint}'?" if hint else "")
            )
        return v


class ConvexMPC(Controller):
    def __init__(self, params: ConvexMPCParams) -> None:
        self.p = params
        self.weights = MPCWeights(np.asarray(params.q_weights), params.r_weight, params.mu, params.f_min, params.f_max)
        self.gait_table = load_gait(params.gait)
        self.schedule = [(c.time, load_gait(c.gait, "controller.params.gait_schedule")) for c in params.gait_schedule]

    # -- set-up ---------------------------------------------------------------------------------
    def reset(self, context: ControlContext, state: RobotState) -> None:
        robot = context.robot
        from gaitstack_mpc.leg_dynamics import LegDynamics  # Pinocchio and OSQP load with the first
        from gaitstack_mpc.qp_solvers import SOLVERS  # controller, not with the plugin (CLI start-up)

        self.dyn = LegDynamics(robot)
        n = self.dyn.n_feet
        if self.gait_table.n_legs != n:
            raise GaitstackError(
                f"gait '{self.gait_table.name}' has {self.gait_table.n_legs} legs, robot {n} feet",
                where="controller.params.gait",
            )
        self.control_dt = context.control_dt
        self.ticks_per_solve = max(int(round(self.p.mpc_period / context.control_dt)), 1)
        self.solver = SOLVERS[self.p.formulation](self.p.horizon, n, self.weights, eps=self.p.osqp_eps)
        self.gait = GaitGenerator(self.gait_table, state.t)
        self.height = self.p.body_height or robot.nominal_base_height
        self.step_height = self.p.step_height
        self.torque_limits = robot.torque_limits
        self.inertia = self.dyn.centroidal_inertia(state)  # at the starting (stand) pose
        # nominal foot positions in the base frame at the stand pose: the "hips" of the foothold heuristic
        rot = state.rotation
        self.hip_body = (rot.T @ (state.foot_pos - state.base_pos).T).T  # (n, 3)
        self.hip_body[:, 2] = 0.0
        # the robot starts standing at nominal height: that places the ground under its feet
        ground0 = state.base_pos[2] - robot.nominal_base_height
        self.ground = GroundPlane(state.foot_pos, float(state.foot_pos[:, 2].mean() - ground0))
        self.ref_xy = state.base_pos[:2].copy()
        self.ref_yaw = float(state.rpy[2])
        self.forces = np.tile([0.0, 0.0, self.dyn.mass * -GRAVITY / n], (n, 1))  # (n, 3) [N]
        self.liftoff = state.foot_pos.copy()
        self.footholds = state.foot_pos.copy()  # planned touchdown points (n, 3) [m]
        self.prev_state = self.gait.leg_state.copy()
        self.tick = 0
        self.solve_times: list[float] = []
        self.osqp_times: list[float] = []
        self.iterations: list[int] = []
        self.failures = 0
        self.failures_in_a_row = 0
        self.fallback_ticks = 0
        self.fallback_entries = 0
        self.statuses: dict[str, int] = {}
        self._stand_q = robot.pose("stand")  # (n,) [rad]: the safe pose of the fallback
        self._kp, self._kd = robot.kp, robot.kd
        self._zeros = np.zeros(robot.n_joints)
        self._schedule = list(self.schedule)
        self._t0 = state.t
        self._agree = np.zeros(n)  # ticks where the planned stance equals the sensed contact, per leg
        self._ticks = 0
        self._foot_names = robot.foot_names

    # -- reference ------------------------------------------------------------------------------
    def _advance_reference(self, state: RobotState, cmd: VelocityCommand) -> None:
        dt = self.control_dt
        self.ref_yaw += cmd.yaw_rate * dt
        self.ref_xy += (yaw_rotation(self.ref_yaw)[:2, :2] @ np.array([cmd.vx, cmd.vy])) * dt
        err = self.ref_xy - state.base_pos[:2]
        norm = np.linalg.norm(err)
        if norm > self.p.max_position_error:
            self.ref_xy = state.base_pos[:2] + err * self.p.max_position_error / norm
        yaw = self._unwrapped_yaw(state)
        self.ref_yaw = yaw + float(np.clip(self.ref_yaw - yaw, -self.p.max_yaw_error, self.p.max_yaw_error))

    def _unwrapped_yaw(self, state: RobotState) -> float:
        yaw = float(self._rpy[2])
        return self.ref_yaw + float(np.angle(np.exp(1j * (yaw - self.ref_yaw))))

    def _instance(self, state: RobotState, cmd: VelocityCommand) -> MPCInstance:
        H, dt = self.p.horizon, self.p.mpc_dt
        rpy = self._rpy.copy()
        rpy[2] = self._unwrapped_yaw(state)
        x0 = np.concatenate([rpy, state.base_pos, state.rotation @ state.base_ang_vel, state.base_lin_vel, [GRAVITY]])
        # the reference over the horizon: the command's velocity turned by the planned yaw, integrated
        # from the position reference, at the body height above the ground plane (vectorised over H)
        yaw = self.ref_yaw + cmd.yaw_rate * dt * np.arange(1, H + 1)  # (H,)
        c, s = np.cos(yaw), np.sin(yaw)
        v = np.stack([c * cmd.vx - s * cmd.vy, s * cmd.vx + c * cmd.vy], axis=1)  # (H, 2) world [m/s]
        steps = np.empty((H + 1, 2))
        steps[0], steps[1:] = self.ref_xy, v * dt
        xy = np.cumsum(steps, axis=0)[1:]  # (H, 2): ref_xy + sum of v dt, in the order of a loop
        x_ref = np.zeros((H, N_STATE))
        x_ref[:, 2], x_ref[:, 3:5] = yaw, xy
        x_ref[:, 5] = self.ground.heights(xy[:, 0], xy[:, 1]) + self.height
        x_ref[:, 8], x_ref[:, 9:11], x_ref[:, 12] = cmd.yaw_rate, v, GRAVITY
        contact = self.gait.contact_schedule(state.t, dt, H)
        # now: planned stance (a leg that lost contact keeps pushing to find the ground) or early touchdown
        contact[0] = (self.gait.desired_state == LegState.STANCE) | (self.gait.leg_state == LegState.EARLY_CONTACT)
        feet = np.repeat(state.foot_pos[None], H, axis=0)  # (H, n, 3)
        swinging = self.gait.leg_state == LegState.SWING
        feet[1:, swinging] = self.footholds[swinging]  # a swinging leg bears load where it will land
        com = x_ref[:, 3:6].copy()  # (H, 3)
        com[0] = state.base_pos
        r = feet - com[:, None, :]
        return MPCInstance(x0, x_ref, r, contact, np.concatenate([[rpy[2]], yaw[:-1]]), dt, self.dyn.mass, self.inertia)

    def _solve(self, state: RobotState, cmd: VelocityCommand) -> None:
        start = time.perf_counter()
        inst = self._instance(state, cmd)
        try:
            result = self.solver.solve(inst)
            ok, status = result.ok, result.status
        except Exception as exc:  # the controller must never crash on the solver; the status says why
            detail = str(exc).strip().splitlines()[0][:80] if str(exc).strip() else ""
            ok, status, result = False, f"error: {type(exc).__name__}" + (f": {detail}" if detail else ""), None
        self.statuses[status] = self.statuses.get(status, 0) + 1
        contact0 = inst.contact[0]
        if ok and result is not None:
            self.forces = result.u[0].reshape(-1, 3)
            self.osqp_times.append(result.solve_time_s)
            self.iterations.append(result.iterations)
            self.failures_in_a_row = 0
        else:
            self.failures += 1
            self.failures_in_a_row += 1
            if self.failures_in_a_row == self.p.fallback_after:
                self.fallback_entries += 1
            n_st = max(int(contact0.sum()), 1)
            share = np.zeros_like(self.forces)
            share[contact0, 2] = self.dyn.mass * -GRAVITY / n_st  # weight sharing on the stance feet
            self.forces = (
                np.where(contact0[:, None], self.forces, 0.0) if np.any(self.forces[contact0, 2] > 0) else share
            )
        self.forces[~contact0] = 0.0
        self.solve_times.append(time.perf_counter() - start)

    # -- control --------------------------------------------------------------------------------
    def takeover(self, previous: Controller, context: ControlContext, state: RobotState) -> None:
        """Continue the walk ``previous`` (another convex-mpc, already reset) was running, in this
        controller's gait and settings: the gait generator, ground estimate, position and heading
        references, forces and swing bookkeeping carry over, and this gait is requested (it takes
        over at the end of the running cycle, as any gait switch). A gait scheduler calls it to change
        gaits mid-walk without the jolt of a fresh reset."""
        if not isinstance(previous, ConvexMPC):
            self.reset(context, state)
            return
        for name in (
            "gait",
            "ground",
            "ref_xy",
            "ref_yaw",
            "forces",
            "liftoff",
            "footholds",
            "prev_state",
            "tick",
            "_t0",
        ):
            setattr(self, name, getattr(previous, name))
        self.ref_xy, self.liftoff, self.footholds = self.ref_xy.copy(), self.liftoff.copy(), self.footholds.copy()
        self._schedule = []
        self.gait.request_gait(self.gait_table)

    def request_gait(self, name_or_table: str | GaitTable) -> None:
        table = load_gait(name_or_table) if isinstance(name_or_table, str) else name_or_table
        self.gait.request_gait(table)

    def compute(self, state: RobotState, command: VelocityCommand) -> JointCommand:
        while self._schedule and state.t - self._t0 >= self._schedule[0][0]:
            self.gait.request_gait(self._schedule.pop(0)[1])
        self._rpy = state.rpy  # once per tick: quaternion -> roll, pitch, yaw
        legs = self.gait.update(state.t, state.foot_contact)
        self.ground.update(state.foot_pos, state.foot_contact)
        self._agree += (self.gait.desired_state == LegState.STANCE) == state.foot_contact
        self._ticks += 1
        swing = legs == LegState.SWING
        started = swing & ~(self.prev_state == LegState.SWING)
        self.liftoff[started] = state.foot_pos[started]
        self.prev_state = legs.copy()
        self._advance_reference(state, command)
        if self.tick % self.ticks_per_solve == 0:
            self._solve(state, command)
        self.tick += 1
        self.dyn.update(state, swing)
        if self.in_fallback:
            self.fallback_ticks += 1
            return self._stand_command(state)
        tau = np.zeros(len(state.q))
        yaw = float(self._rpy[2])
        v_des = yaw_rotation(yaw) @ np.array([command.vx, command.vy, 0.0])
        kp, kd = np.asarray(self.p.swing_kp), np.asarray(self.p.swing_kd)
        for i in range(self.dyn.n_feet):
            joints = self.dyn.leg_joints[i]
            jac = self.dyn.leg_jacobian(i)
            if not swing[i]:
                tau[joints] = -jac.T @ self.forces[i]
                if self.p.stance_gravity_compensation:
                    tau[joints] += self.dyn.bias[self.dyn.leg_v[i]]
                continue
            t_swing = float(self.gait.swing_duration[i])
            s = float(self.gait.phase[i])
            target = plan_foothold(
                self.hip_body[i],
                state.base_pos,
                yaw,
                state.base_lin_vel,
                v_des,
                command.yaw_rate,
                float(self.gait.stance_duration[i]),
                (1 - s) * t_swing,
                self.height,
                0.0,
            )
            target[2] = self.ground.height(target[0], target[1]) + self.ground.site_above_ground
            self.footholds[i] = target
            p_ref, v_ref, a_ref = swing_point(self.liftoff[i], target, self.step_height, s, t_swing)
            force = kp * (p_ref - state.foot_pos[i]) + kd * (v_ref - self.dyn.foot_vel[i])
            tau_leg = jac.T @ force
            if self.p.feedforward:
                lam = self.dyn.op_inertia[i]
                tau_leg += jac.T @ (lam @ (a_ref - self.dyn.jdot_qdot[i])) + self.dyn.bias[self.dyn.leg_v[i]]
            tau[joints] = tau_leg
        return JointCommand(
            self._zeros, self._zeros, self._zeros, self._zeros, np.clip(tau, -self.torque_limits, self.torque_limits)
        )

    @property
    def in_fallback(self) -> bool:
        """True while the QP has failed ``fallback_after`` times in a row (and not succeeded since)."""
        return 0 < self.p.fallback_after <= self.failures_in_a_row

    def _stand_command(self, state: RobotState) -> JointCommand:
        """The fallback: joint PD to the stand pose, feed-forward ``-J_i^T f_i + G_i`` with the weight
        shared equally by the feet on the ground, ``f_i = (0, 0, m g / n_contact)`` [N] (all feet if none
        touch). It needs no QP and holds a robot whose stand pose holds under plain PD."""
        on_ground = state.foot_contact if np.any(state.foot_contact) else np.ones(self.dyn.n_feet, dtype=bool)
        weight = np.array([0.0, 0.0, self.dyn.mass * -GRAVITY / int(on_ground.sum())])
        tau = np.zeros(len(state.q))
        for i in range(self.dyn.n_feet):
            joints = self.dyn.leg_joints[i]
            tau[joints] = self.dyn.bias[self.dyn.leg_v[i]]
            if on_ground[i]:
                tau[joints] += -self.dyn.leg_jacobian(i).T @ weight
        self.forces = np.where(on_ground[:, None], weight[None, :], 0.0)
        return JointCommand(
            self._stand_q,
            self._zeros,
            self._kp,
            self._kd,
            np.clip(tau, -self.torque_limits, self.torque_limits),
        )

    def signals(self) -> dict[str, Any]:
        return {
            "mpc_fz": self.forces[:, 2].copy(),
            "planned_stance": (self.gait.desired_state == LegState.STANCE).copy(),
            "leg_state": self.gait.leg_state.copy(),
        }

    def metrics(self) -> dict[str, Any]:
        times = np.array(self.solve_times) * 1e3
        return {
            "gait": self.gait.table.name,
            "formulation": self.p.formulation,
            "horizon": self.p.horizon,
            "solves": len(self.solve_times),
            "failures": self.failures,
            "fallback_entries": self.fallback_entries,
            "fallback_s": self.fallback_ticks * self.control_dt,
            "statuses": dict(self.statuses),
            "gait_switches": self.gait.switches,
            "tick_ms": {
                "median": float(np.median(times)) if len(times) else None,
                "p99": float(np.percentile(times, 99)) if len(times) else None,
                "max": float(times.max()) if len(times) else None,
            },
            "osqp_iterations_median": float(np.median(self.iterations)) if self.iterations else None,
            "contact_agreement": float(self._agree.mean() / max(self._ticks, 1)),
            "contact_agreement_per_leg": dict(zip(self._foot_names, (self._agree / max(self._ticks, 1)).tolist())),
        }

    def write_plots(self, recording: Any, run_dir: Any) -> dict[str, Any]:
        from gaitstack_mpc.mpc_plots import plot_mpc_run

        return {"mpc": plot_mpc_run(recording, run_dir / "mpc.png", self._foot_names)}
