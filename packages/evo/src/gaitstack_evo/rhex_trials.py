"""Automated gait trials of ``rhex``, as a state machine like the real system's.

::

    HOME --reset--> RUNUP --past run-up distance--> EXPERIMENT --corridor length covered--> DONE
      ^               |                                   |
      +---- ABORT <---+-- left the corridor / flipped / stalled (no progress in stall_time) --+
           (redo the trial up to `retries` times, then FAILED)

During run-up and experiment the robot steers to stay on the corridor's line (y = 0, heading 0) with
a yaw-rate command ``-k_y y - k_psi yaw`` to the clock gait. Measured over the experiment: time,
average speed v_av, and the average mechanical power P_av = mean over time of sum_hips |tau * qdot|
(both motoring and braking count, as a motor pays for both; electrical losses are not modelled).
Costs: specific resistance f_sr = P_av / (m g v_av) and speed-weighted f_v = P_av / (m g v_av^3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

import mujoco
import numpy as np
from gaitstack import (
    ControlContext,
    Params,
    RobotDescription,
    RobotState,
    Task,
    VelocityCommand,
    build_world,
    component_ref,
    rollout,
    steps_per_tick,
)
from gaitstack_rewards.fitness import specific_resistance, speed_weighted_resistance
from pydantic import Field

from gaitstack_evo.clock_gait import ClockGait, ClockGaitParams

TerrainRef = component_ref("terrains")


class TrialState(Enum):
    HOME = "home"
    RUNUP = "runup"
    EXPERIMENT = "experiment"
    DONE = "done"
    ABORT = "abort"
    FAILED = "failed"


@dataclass(frozen=True)
class Situation:
    """What the state machine sees each tick."""

    x: float  # progress along the corridor [m]
    y: float  # lateral offset [m]
    tilt: float  # [rad]
    progress_in_window: float  # distance made good over the last stall_time [m]
    elapsed: float  # time in the current state [s]


class TrialParams(Params):
    corridor_length: float = Field(8.0, gt=0, description="measured experiment length [m]")
    runup: float = Field(1.0, ge=0, description="run-up distance before the measurement [m]")
    corridor_half_width: float = Field(0.5, gt=0, description="abort beyond |y| [m]")
    max_tilt: float = Field(1.0, gt=0, description="abort (flipped) beyond this tilt [rad]")
    stall_time: float = Field(3.0, gt=0, description="window of the stall check [s]")
    stall_progress: float = Field(0.05, ge=0, description="abort when less progress in the window [m]")
    max_time: float = Field(90.0, gt=0, description="abort a state that lasts longer [s]")
    retries: int = Field(2, ge=0, description="redos of an aborted trial")
    k_y: float = Field(1.0, description="steering gain on the lateral offset [rad/s per m]")
    k_psi: float = Field(1.5, description="steering gain on the heading [rad/s per rad]")
    friction: float = Field(1.0, gt=0, description="ground friction [-]")
    failed_cost: float = Field(1e3, gt=0, description="cost of a trial that failed every attempt")
    heading_noise: float = Field(0.02, ge=0, description="std of the start heading per attempt [rad]")
    physics_dt: float = Field(0.001, gt=0, description="physics step of the trial world [s]")
    fast_path: bool = Field(
        True,
        description="run each attempt as open-loop chunks in MuJoCo's C rollout, steered once per chunk "
        "(steered_rollout.py: speed and specific resistance within 1 % of the loop's at 20 ms), instead of "
        "the gaitstack run loop (steered every tick; about 4x slower)",
    )
    steer_period: float = Field(0.02, gt=0, description="fast path: the steering command is held this long [s]")


def next_state(state: TrialState, s: Situation, p: TrialParams) -> tuple[TrialState, str | None]:
    """One transition of the trial state machine; returns the new state and an abort reason."""
    if state is TrialState.HOME:
        return TrialState.RUNUP, None
    if state in (TrialState.RUNUP, TrialState.EXPERIMENT):
        if abs(s.y) > p.corridor_half_width:
            return TrialState.ABORT, "left the corridor"
        if s.tilt > p.max_tilt:
            return TrialState.ABORT, "flipped"
        if s.elapsed > p.stall_time and s.progress_in_window < p.stall_progress:
            return TrialState.ABORT, "stalled"
        if s.elapsed > p.max_time:
            return TrialState.ABORT, "timed out"
        if state is TrialState.RUNUP and s.x >= p.runup:
            return TrialState.EXPERIMENT, None
        if state is TrialState.EXPERIMENT and s.x >= p.runup + p.corridor_length:
            return TrialState.DONE, None
    return state, None


@dataclass
class TrialResult:
    status: str  # "done" or "failed"
    attempts: int
    speed: float = 0.0  # [m/s]
    power: float = 0.0  # [W]
    specific_resistance: float = math.inf
    speed_weighted_resistance: float = math.inf
    aborts: list[str] = field(default_factory=list)

    def cost(self, kind: str, failed_cost: float) -> float:
        if self.status != "done":
            return failed_cost
        value = self.specific_resistance if kind == "sr" else self.speed_weighted_resistance
        return float(min(value, failed_cost))


class CorridorTrial(Task):
    """One attempt as a task of the core rollout: the state machine above picks the state each tick
    and steers the gait along the corridor; ``outcome`` is (v_av [m/s], P_av [W]) when DONE, or the
    abort reason. ``energy_after_step`` adds sum |tau qdot| dt over the experiment."""

    def __init__(self, params: TrialParams, control_dt: float) -> None:
        self.p, self.control_dt = params, control_dt
        # the state machine ends every attempt: a state lasting longer than max_time aborts
        self.duration = 2 * params.max_time + 2 * params.stall_time
        self.outcome: tuple[float, float] | str | None = None

    def reset(self, context: ControlContext, state: RobotState) -> None:
        self.trial, _ = next_state(TrialState.HOME, Situation(0, 0, 0, 0, 0), self.p)
        self.entered, self.x0 = state.t, float(state.base_pos[0])
        self.history: list[tuple[float, float]] = []
        self.energy, self.t_exp, self.x_exp = 0.0, 0.0, 0.0
        self.outcome = None

    def command(self, state: RobotState) -> VelocityCommand:
        p, t = self.p, state.t
        x, y = float(state.base_pos[0]) - self.x0, float(state.base_pos[1])
        _, qx, qy, _ = state.base_quat
        tilt = math.acos(max(-1.0, min(1.0, 1 - 2 * (qx * qx + qy * qy))))
        self.history.append((t, x))
        while self.history and t - self.history[0][0] > p.stall_time:
            self.history.pop(0)
        new, reason = next_state(self.trial, Situation(x, y, tilt, x - self.history[0][1], t - self.entered), p)
        if new is TrialState.ABORT:
            self.outcome = reason or "aborted"
        elif new is not self.trial:
            self.entered = t
            if new is TrialState.EXPERIMENT:
                self.energy, self.t_exp, self.x_exp = 0.0, t, x
            if new is TrialState.DONE:
                duration = t - self.t_exp
                self.outcome = ((x - self.x_exp) / duration, self.energy / duration)
            self.trial = new
        return VelocityCommand(0.0, 0.0, -p.k_y * y - p.k_psi * float(state.rpy[2]))

    def done(self, state: RobotState) -> bool:
        return self.outcome is not None

    def energy_after_step(self, world, data: mujoco.MjData) -> None:
        if self.trial is TrialState.EXPERIMENT:
            ix = world.indices
            self.energy += (
                float(np.abs(data.actuator_force[ix.actuators] * data.qvel[ix.joint_dof]).sum()) * self.control_dt
            )

    def evaluate(self, recording, fell, metrics):
        return {"success": isinstance(self.outcome, tuple)}


class RhexTrialRunner:
    def __init__(
        self,
        robot: RobotDescription,
        params: TrialParams | None = None,
        physics_dt: float | None = None,
        control_dt: float = 0.002,
    ) -> None:
        """``physics_dt``: the trial's physics step [s] (default ``params.physics_dt``)."""
        self.p = params or TrialParams()
        physics_dt = self.p.physics_dt if physics_dt is None else physics_dt
        self.robot = robot
        ground = TerrainRef.of("flat", friction=self.p.friction).build()
        self.world = build_world(robot, [("flat", ground)], physics_dt=physics_dt)
        self.mass = float(self.world.model.body_mass.sum())
        self.physics_dt, self.control_dt = physics_dt, control_dt
        steps_per_tick(physics_dt, control_dt)  # a whole number of physics steps per tick, or a clear error
        self._fast = None
        if self.p.fast_path:
            from gaitstack_evo.steered_rollout import SteeredChunkTrial  # it uses this module's state machine

            self._fast = SteeredChunkTrial(self.world, self.p, control_dt)

    def run(self, gait: ClockGaitParams, rng: np.random.Generator | None = None) -> TrialResult:
        """One trial, redone after an abort; each attempt starts with a small random heading error
        (std ``heading_noise``), as a real robot never returns home exactly."""
        rng = rng or np.random.default_rng(0)
        aborts: list[str] = []
        for attempt in range(1, self.p.retries + 2):
            outcome = self._attempt(gait, float(rng.normal(0.0, self.p.heading_noise)))
            if isinstance(outcome, str):
                aborts.append(outcome)
                continue
            speed, power = outcome
            return TrialResult(
                "done",
                attempt,
                speed,
                power,
                specific_resistance(power, self.mass, speed),
                speed_weighted_resistance(power, self.mass, speed),
                aborts,
            )
        return TrialResult("failed", self.p.retries + 1, aborts=aborts)

    def _attempt(self, gait: ClockGaitParams, heading: float) -> tuple[float, float] | str:
        """HOME: a fresh simulation at the start (heading [rad]); then run-up and experiment."""
        if self._fast is not None:
            return self._fast.run(gait, heading)
        world = self.world
        data = world.make_data()
        adr = world.indices.base_qpos
        data.qpos[adr + 3 : adr + 7] = [math.cos(heading / 2), 0.0, 0.0, math.sin(heading / 2)]
        mujoco.mj_forward(world.model, data)
        trial = CorridorTrial(self.p, self.control_dt)
        rollout(
            world,
            ClockGait(gait),
            control_dt=self.control_dt,
            task=trial,
            detect_falls=False,
            data=data,
            on_tick=lambda k, n, d: trial.energy_after_step(world, d),
        )
        return trial.outcome if trial.outcome is not None else "timed out"
