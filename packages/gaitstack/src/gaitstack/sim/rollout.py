"""One rollout for everything that simulates a controller: runs, fitness episodes, tuning trials.

:func:`rollout` is the run loop (:mod:`gaitstack.sim.run_loop`: state, command, controller, PD
servos evaluated by MuJoCo, every signal recorded, falls detected) on a world a plugin built, with
either a :class:`~gaitstack.task.Task` or a constant velocity command for ``duration`` seconds.
The physics step is the world's (``world.model.opt.timestep``); the control period must be a whole
multiple of it, checked in one place (:func:`~gaitstack.sim.run_loop.steps_per_tick`). A fitness
function reads the returned :class:`~gaitstack.sim.recorder.Recording`.

The fast path for controllers whose joint commands depend on time only (open-loop gaits):
:func:`open_loop_controls` tabulates the physics-rate actuator controls once, and
:func:`batch_rollout` steps many such control sequences in MuJoCo's C rollout
(``mujoco.rollout``), with no Python per step. Both use the same world, PD law and step ratio as
:func:`rollout`::

    import gaitstack
    world = gaitstack.build_world(robot, [("flat", terrain)], physics_dt=0.002)
    result = gaitstack.rollout(world, controller, duration=10.0, control_dt=0.01)
    distance = result.recording.base_pos[-1, 0] - result.recording.base_pos[0, 0]
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from gaitstack.controller import ControlContext, Controller
from gaitstack.sim.command_applier import CommandApplier
from gaitstack.sim.recorder import Recording
from gaitstack.sim.run_loop import run_loop, steps_per_tick
from gaitstack.sim.state_reader import StateReader
from gaitstack.task import Task
from gaitstack.types import RobotState, VelocityCommand
from gaitstack.world.builder import World

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


@dataclass
class RolloutResult:
    """What a rollout returns: the recording (T ticks), whether and why it fell, the simulated time
    [s] and the final MjData."""

    recording: Recording
    fell: bool
    fall_reason: str | None
    duration_s: float
    data: mujoco.MjData
    diverged: bool = False  # the simulation blew up (non-finite state, MuJoCo instability warning)
    diverge_reason: str | None = None


class ConstantCommand(Task):
    """A task that sends one velocity command for ``duration`` seconds and judges nothing."""

    def __init__(self, duration: float, command: VelocityCommand | None = None) -> None:
        self.duration = duration
        self._command = command or VelocityCommand()

    def command(self, state: RobotState) -> VelocityCommand:
        return self._command

    def evaluate(self, recording, fell, metrics):
        return {"success": not fell}


def rollout(
    world: World,
    controller: Controller,
    *,
    control_dt: float,
    duration: float | None = None,
    task: Task | None = None,
    command: VelocityCommand | None = None,
    detect_falls: bool = True,
    data: mujoco.MjData | None = None,
    on_tick: Callable[[int, int, mujoco.MjData], None] | None = None,
    seed: int = 0,
) -> RolloutResult:
    """Simulate ``controller`` on ``world`` at ``control_dt`` [s] (a multiple of the world's physics
    step) under ``task``, or under the constant ``command`` (default zero) for ``duration`` [s].
    ``data``: a start state (default ``world.make_data()``). Ends at the duration, the task's
    ``done`` or a fall (with ``detect_falls``). ``seed`` reaches the components through
    ``ControlContext.rng``."""
    if task is None:
        if duration is None:
            raise TypeError("rollout needs a task or a duration")
        task = ConstantCommand(duration, command)
    physics_dt = float(world.model.opt.timestep)
    result = run_loop(
        world,
        controller,
        task,
        physics_dt=physics_dt,
        control_dt=control_dt,
        detect_falls=detect_falls,
        on_tick=on_tick,
        data=data,
        seed=seed,
    )
    rec = result.recording
    simulated = float(rec.t[-1] - rec.t[0]) if rec.n else 0.0
    return RolloutResult(
        rec, result.fell, result.fall_reason, simulated, result.data, result.diverged, result.diverge_reason
    )


def open_loop_controls(world: World, controller: Controller, duration: float, control_dt: float) -> np.ndarray:
    """The (nstep, nu) physics-rate actuator controls of a controller whose commands depend on time
    only, for ``duration`` [s]; also writes the commanded PD gains into the world's model (they must
    be constant over the rollout). The controller sees the start state with the clock advanced."""
    nsub = steps_per_tick(float(world.model.opt.timestep), control_dt)
    data = world.make_data()
    state = StateReader(world).read(data)
    applier = CommandApplier(world)
    controller.reset(ControlContext(world.robot, world, float(world.model.opt.timestep), control_dt), state)
    ticks = int(math.ceil(duration / control_dt - 1e-9))
    zero = VelocityCommand()
    out = np.empty((ticks * nsub, world.model.nu))
    for k in range(ticks):
        applier.apply(data, controller.compute(dataclasses.replace(state, t=k * control_dt), zero))
        out[k * nsub : (k + 1) * nsub] = data.ctrl
    return out


def initial_state(world: World) -> np.ndarray:
    """The world's start state in ``mjSTATE_FULLPHYSICS`` layout (nstate,)."""
    data = world.make_data()
    mujoco.mj_forward(world.model, data)
    state = np.empty(mujoco.mj_stateSize(world.model, STATE_SPEC))
    mujoco.mj_getState(world.model, data, state, STATE_SPEC)
    return state


def batch_rollout(world: World, controls: np.ndarray, threads: int = 1) -> np.ndarray:
    """Step (nbatch, nstep, nu) control sequences from the world's start state in MuJoCo's C rollout;
    returns the states (nbatch, nstep, nstate) in ``mjSTATE_FULLPHYSICS`` layout (time, qpos, qvel,
    act, ...). Use :func:`open_loop_controls` for the controls."""
    from mujoco import rollout as mj_rollout

    datas = [mujoco.MjData(world.model) for _ in range(max(threads, 1))]
    state, _ = mj_rollout.rollout(world.model, datas, initial_state(world)[None, :], controls)
    return state
