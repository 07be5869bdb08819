"""Open-loop clock-gait rollouts in MuJoCo's C rollout (``mujoco.rollout``), many at once.

With no steering (zero yaw-rate command), the ``rhex-clock`` command depends only on time: the
reference, its low-pass filter and constant PD gains. So the whole control sequence of a trial is
computed up front, and ``mujoco.rollout.rollout`` steps every candidate in C (optionally over
threads), with no Python per step. The PD servo law runs inside MuJoCo as usual
(``ctrl = q_ref + kd / kp * qd_ref``, see :mod:`gaitstack.sim.command_applier`).

Shapes: ``controls`` (nbatch, nstep, nu); returned states (nbatch, nstep, nstate) in
``mjSTATE_FULLPHYSICS`` layout (time, qpos, qvel, act, ...).
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
from gaitstack.controller import ControlContext
from gaitstack.sim.command_applier import CommandApplier
from gaitstack.sim.state_reader import StateReader
from gaitstack.types import VelocityCommand
from gaitstack.world.builder import World
from mujoco import rollout

from gaitstack_evo.clock_gait import ClockGait, ClockGaitParams

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


def clock_gait_controls(world: World, gait: ClockGaitParams, seconds: float, control_dt: float) -> np.ndarray:
    """The (nstep, nu) physics-rate control sequence of an unsteered clock gait; sets the model's PD
    gains (they are constant over a trial)."""
    physics_dt = float(world.model.opt.timestep)
    data = world.make_data()
    reader, applier = StateReader(world), CommandApplier(world)
    state = reader.read(data)
    controller = ClockGait(gait)
    controller.reset(ControlContext(world.robot, world, physics_dt, control_dt), state)
    nsub = max(int(round(control_dt / physics_dt)), 1)
    ticks = int(round(seconds / control_dt))
    zero = VelocityCommand()
    out = np.empty((ticks * nsub, world.model.nu))
    for k in range(ticks):
        applier.apply(data, controller.compute(dataclasses.replace(state, t=k * control_dt), zero))
        out[k * nsub:(k + 1) * nsub] = data.ctrl
    return out


def initial_state(world: World) -> np.ndarray:
    data = world.make_data()
    mujoco.mj_forward(world.model, data)
    state = np.empty(mujoco.mj_stateSize(world.model, STATE_SPEC))
    mujoco.mj_getState(world.model, data, state, STATE_SPEC)
    return state


def rollout_controls(world: World, controls: np.ndarray, threads: int = 1) -> np.ndarray:
    """Roll out (nbatch, nstep, nu) controls from the world's initial state; (nbatch, nstep, nstate)."""
    datas = [mujoco.MjData(world.model) for _ in range(max(threads, 1))]
    state, _ = rollout.rollout(world.model, datas, initial_state(world)[None, :], controls)
    return state
