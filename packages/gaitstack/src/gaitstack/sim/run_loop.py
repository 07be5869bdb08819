"""The run loop: control at ``control_dt``, physics at ``physics_dt``, every signal recorded.

::

    for each control tick k:
        state   = read(data)                  # sensors (perfect state)
        command = task.command(state)         # velocity command
        joint   = controller.compute(state, command)
        apply(joint)                          # PD servo set-points, evaluated by MuJoCo
        record(state, command, joint)
        stop if fallen or task.done(state)
        mj_step x (control_dt / physics_dt)
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import mujoco

from gaitstack.controller import ControlContext, Controller
from gaitstack.sim.command_applier import CommandApplier
from gaitstack.sim.fall_detection import FallDetector
from gaitstack.sim.recorder import Recorder, Recording
from gaitstack.sim.state_reader import StateReader
from gaitstack.task import Task
from gaitstack.world.builder import World


@dataclass
class LoopResult:
    recording: Recording
    fell: bool
    fall_reason: str | None
    wall_time_s: float
    data: mujoco.MjData


def steps_per_tick(physics_dt: float, control_dt: float) -> int:
    ratio = control_dt / physics_dt
    steps = int(round(ratio))
    if steps < 1 or abs(ratio - steps) > 1e-6:
        from gaitstack.errors import GaitstackError

        raise GaitstackError(
            f"control_dt ({control_dt}) must be a whole multiple of physics_dt ({physics_dt})",
            where="run.control_dt",
            fix="Choose e.g. physics_dt = 0.001 and control_dt = 0.002",
        )
    return steps


def run_loop(
    world: World,
    controller: Controller,
    task: Task,
    *,
    physics_dt: float,
    control_dt: float,
    detect_falls: bool = True,
    on_tick: Callable[[int, int, mujoco.MjData], None] | None = None,
    data: mujoco.MjData | None = None,
    seed: int = 0,
) -> LoopResult:
    """Run ``task`` with ``controller`` on ``world`` for at most ``task.duration`` seconds.

    ``on_tick(k, n_ticks, data)`` is called after each tick's physics steps (progress, video).
    ``data``: the start state (default ``world.make_data()``). ``seed``: the manifest's, handed to the
    components through :meth:`ControlContext.rng`.
    """
    nstep = steps_per_tick(physics_dt, control_dt)
    model = world.model
    data = world.make_data() if data is None else data
    reader = StateReader(world)
    applier = CommandApplier(world)
    detector = FallDetector(world)
    context = ControlContext(world.robot, world, physics_dt, control_dt, seed)
    n_ticks = max(int(math.ceil(task.duration / control_dt - 1e-9)), 1)
    recorder = Recorder(n_ticks + 1, world.robot.joint_names, world.robot.foot_names, len(world.terrains))
    state = reader.read(data)
    controller.reset(context, state)
    task.reset(context, state)
    fell = False
    pushed = False
    base_body = world.indices.base_body
    start = time.perf_counter()
    for k in range(n_ticks + 1):
        state = reader.read(data)
        command = task.command(state)
        joint = controller.compute(state, command)
        applier.apply(data, joint)
        recorder.record(state, command, joint, controller.signals())
        if detect_falls and detector.fallen(state):
            fell = True
            break
        if k == n_ticks or task.done(state):
            break
        wrench = task.disturbance(state)
        if wrench is not None:
            data.xfrc_applied[base_body] = wrench
        elif pushed:
            data.xfrc_applied[base_body] = 0.0
        pushed = wrench is not None
        mujoco.mj_step(model, data, nstep)
        if on_tick is not None:
            on_tick(k, n_ticks, data)
    wall = time.perf_counter() - start
    return LoopResult(recorder.finish(), fell, detector.reason if fell else None, wall, data)
