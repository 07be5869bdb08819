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
from gaitstack.controller import ControlContext
from gaitstack.robot import RobotDescription
from gaitstack.sim.command_applier import CommandApplier
from gaitstack.sim.state_reader import StateReader
from gaitstack.specs import Params
from gaitstack.types import VelocityCommand
from gaitstack.world.builder import build_world
from gaitstack.world.flat import FlatGround, FlatParams
from gaitstack_rewards.fitness import specific_resistance, speed_weighted_resistance
from pydantic import Field

from gaitstack_evo.clock_gait import ClockGait, ClockGaitParams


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


class RhexTrialRunner:
    def __init__(self, robot: RobotDescription, params: TrialParams | None = None, physics_dt: float = 0.001,
                 control_dt: float = 0.002) -> None:
        self.p = params or TrialParams()
        self.robot = robot
        self.world = build_world(robot, [("flat", FlatGround(FlatParams(friction=self.p.friction)))], physics_dt=physics_dt)
        self.mass = float(self.world.model.body_mass.sum())
        self.physics_dt, self.control_dt = physics_dt, control_dt
        self.nstep = int(round(control_dt / physics_dt))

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
            return TrialResult("done", attempt, speed, power, specific_resistance(power, self.mass, speed),
                               speed_weighted_resistance(power, self.mass, speed), aborts)
        return TrialResult("failed", self.p.retries + 1, aborts=aborts)

    def _attempt(self, gait: ClockGaitParams, heading: float) -> tuple[float, float] | str:
        """HOME: a fresh simulation at the start (heading [rad]); then run-up and experiment."""
        p, world = self.p, self.world
        data = world.make_data()
        adr = world.indices.base_qpos
        data.qpos[adr + 3 : adr + 7] = [math.cos(heading / 2), 0.0, 0.0, math.sin(heading / 2)]
        mujoco.mj_forward(world.model, data)
        reader, applier = StateReader(world), CommandApplier(world)
        controller = ClockGait(gait)
        state = reader.read(data)
        controller.reset(ControlContext(world.robot, world, self.physics_dt, self.control_dt), state)
        trial, _ = next_state(TrialState.HOME, Situation(0, 0, 0, 0, 0), p)
        entered = data.time
        x0 = float(state.base_pos[0])
        history: list[tuple[float, float]] = []
        energy, t_exp, x_exp = 0.0, 0.0, 0.0
        while True:
            state = reader.read(data)
            x, y = float(state.base_pos[0]) - x0, float(state.base_pos[1])
            w, qx, qy, _ = state.base_quat
            tilt = math.acos(max(-1.0, min(1.0, 1 - 2 * (qx * qx + qy * qy))))
            history.append((data.time, x))
            while history and data.time - history[0][0] > p.stall_time:
                history.pop(0)
            situation = Situation(x, y, tilt, x - history[0][1], data.time - entered)
            new, reason = next_state(trial, situation, p)
            if new is TrialState.ABORT:
                return reason or "aborted"
            if new is not trial:
                entered = data.time
                if new is TrialState.EXPERIMENT:
                    energy, t_exp, x_exp = 0.0, data.time, x
                if new is TrialState.DONE:
                    duration = data.time - t_exp
                    return (x - x_exp) / duration, energy / duration
                trial = new
            yaw = state.rpy[2]
            command = VelocityCommand(0.0, 0.0, -p.k_y * y - p.k_psi * yaw)
            applier.apply(data, controller.compute(state, command))
            mujoco.mj_step(world.model, data, self.nstep)
            if trial is TrialState.EXPERIMENT:
                energy += float(np.abs(data.actuator_force[world.indices.actuators] * data.qvel[world.indices.joint_dof]).sum()) * self.control_dt
