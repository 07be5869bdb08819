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
        stop if diverged (non-finite state, or MuJoCo's bad qpos / qvel / qacc warnings: the
        simulation blew up, MuJoCo reset it, and nothing after that is the robot's motion)
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np

from gaitstack.controller import ControlContext, Controller
from gaitstack.errors import GaitstackError
from gaitstack.sensors.sensor import Sensor
from gaitstack.sim.command_applier import CommandApplier
from gaitstack.sim.fall_detection import FallDetector
from gaitstack.sim.limits import MAX_TICKS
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
    diverged: bool = False
    diverge_reason: str | None = None
    sensor_log: dict[str, list[dict[str, np.ndarray]]] = field(default_factory=dict)  # kept readings by id


INSTABILITY_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC,
)
"""MuJoCo's warnings for a simulation that blew up (it resets the state when they fire)."""


def divergence(data: mujoco.MjData, before: list[int], time_before: float | None = None) -> str | None:
    """Why the simulation diverged since the warning counts ``before`` were taken (and the clock read
    ``time_before``), or None. MuJoCo answers a bad qacc by resetting the state, warnings included,
    so a clock that went backwards is the sign of it."""
    if time_before is not None and data.time <= time_before:
        return (
            f"MuJoCo reset an unstable simulation (bad qpos, qvel or qacc) at t = {time_before:.3f} s "
            "(the clock went back to 0)"
        )
    for kind, count in zip(INSTABILITY_WARNINGS, before):
        if data.warning[kind].number > count:
            name = kind.name.replace("mjWARN_BAD", "").lower()
            return f"MuJoCo reported an unstable simulation (bad {name}) at t = {data.time:.3f} s"
    if not (np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()):
        return f"non-finite state at t = {data.time:.3f} s"
    return None


class DivergenceWatch:
    """:func:`divergence` at a fraction of its cost, for every tick of the run loop: the warning
    counts are read through one view of MjData's warning table (taken once), and the clock and the
    counts are the whole per-tick check. That suffices because MuJoCo checks the state itself at every
    step (``mj_checkPos``, ``mj_checkVel`` before it, ``mj_checkAcc`` before integrating: a value not
    finite or above 1e10 resets the data and counts a warning), so a state that is not finite cannot
    outlive a step unreported; :meth:`final` still checks finiteness once, at the end."""

    def __init__(self, data: mujoco.MjData) -> None:
        self._data = data
        self._number = data.warning.number  # (mjNWARNING,) view, valid for the life of data
        self._kinds = [int(k) for k in INSTABILITY_WARNINGS]
        self._before = [self._number[k] for k in self._kinds]
        self._count = sum(self._before)

    def check(self, time_before: float) -> str | None:
        """Why the last steps diverged (the clock read ``time_before`` before them), or None."""
        data = self._data
        if data.time > time_before:
            number = self._number.tolist()
            if sum(number[k] for k in self._kinds) == self._count:
                return None
        return divergence(data, self._before, time_before)

    def final(self) -> str | None:
        """The full check (non-finite state included), once after the loop."""
        return divergence(self._data, self._before)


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
    tick_info: dict | None = None,
    sensors: list[tuple[str, Sensor]] | None = None,
) -> LoopResult:
    """Run ``task`` with ``controller`` on ``world`` for at most ``task.duration`` seconds.

    ``on_tick(k, n_ticks, data)`` is called after each tick's physics steps (progress, video).
    ``data``: the start state (default ``world.make_data()``). ``seed``: the manifest's, handed to the
    components through :meth:`ControlContext.rng`. ``tick_info``, if given, holds this tick's ``command``
    when ``on_tick`` is called (for overlays). ``sensors``: (id, sensor) pairs read at their rates.
    """
    nstep = steps_per_tick(physics_dt, control_dt)
    model = world.model
    data = world.make_data() if data is None else data
    reader = StateReader(world)
    applier = CommandApplier(world)
    detector = FallDetector(world)
    context = ControlContext(world.robot, world, physics_dt, control_dt, seed)
    ticks = task.duration / control_dt
    if not ticks <= MAX_TICKS:
        raise GaitstackError(
            f"a run of {task.duration} s at control_dt {control_dt} s is {ticks:.3g} ticks; the run loop records "
            f"every tick in memory and takes at most {MAX_TICKS:.0e}",
            where="task.params.duration",
            fix=f"Run at most {MAX_TICKS * control_dt:.0f} s (split longer runs)",
        )
    n_ticks = max(int(math.ceil(ticks - 1e-9)), 1)
    recorder = Recorder(
        n_ticks + 1, world.robot.joint_names, world.robot.foot_names, len(world.terrains), reader.layout
    )
    sensors = sensors or []
    schedule = start_components(world, controller, task, context, data, sensors, reader)
    fell = False
    pushed = False
    diverged: str | None = None
    base_body = world.indices.base_body
    watch = DivergenceWatch(data)
    start = time.perf_counter()
    for k in range(n_ticks + 1):
        if k > 0 and sensors:
            schedule.read(world, data, context)
        state = reader.read(data)
        command = task.command(state)
        joint = controller.compute(state, command)
        applier.apply(data, joint)
        recorder.record(reader.row, state, command, joint, controller.signals())
        if tick_info is not None:
            tick_info["command"] = command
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
        time_before = data.time
        mujoco.mj_step(model, data, nstep)
        diverged = watch.check(time_before)
        if diverged is not None:
            break
        if on_tick is not None:
            on_tick(k, n_ticks, data)
    wall = time.perf_counter() - start
    if diverged is None:
        diverged = watch.final()
    for _, sensor in sensors:
        sensor.close()
    return LoopResult(
        recorder.finish(),
        fell,
        detector.reason if fell else None,
        wall,
        data,
        diverged is not None,
        diverged,
        schedule.log,
    )


def start_components(
    world: World,
    controller: Controller,
    task: Task,
    context: ControlContext,
    data: mujoco.MjData,
    sensors: list[tuple[str, Sensor]],
    reader: StateReader | None = None,
) -> SensorSchedule:
    """What a run does before its first step (and ``gaitstack validate`` with it): the sensors reset
    and read once (so the first reading exists before the components' reset), then the controller and
    the task reset on the start state. Returns the sensors' schedule."""
    for _, sensor in sensors:
        sensor.reset(world)
    schedule = SensorSchedule(sensors)
    schedule.read(world, data, context)
    state = (reader or StateReader(world)).read(data)
    controller.reset(context, state)
    task.reset(context, state)
    return schedule


class SensorSchedule:
    """Reads each sensor when its period has elapsed (``rate_hz``) into ``context.sensors[id]`` and
    keeps every reading due under ``record_hz`` for the run folder. Times are simulation time."""

    def __init__(self, sensors: list[tuple[str, Sensor]]) -> None:
        self.sensors = sensors
        self.next_read = {sid: 0.0 for sid, _ in sensors}
        self.next_record = {sid: 0.0 for sid, _ in sensors}
        self.log: dict[str, list[dict[str, np.ndarray]]] = {sid: [] for sid, _ in sensors}

    def read(self, world: World, data: mujoco.MjData, context: ControlContext) -> None:
        t = data.time + 1e-9
        for sid, sensor in self.sensors:
            if t < self.next_read[sid]:
                continue
            reading = sensor.read(world, data)
            context.sensors[sid] = reading
            period = 1.0 / sensor.rate_hz
            due = self.next_read[sid] + period
            self.next_read[sid] = due if due > t else (math.floor(t / period) + 1) * period  # skip missed periods
            if sensor.record_hz > 0 and t >= self.next_record[sid]:
                self.log[sid].append(reading)
                self.next_record[sid] = t - 1e-9 + 1.0 / sensor.record_hz
