"""Spec records: what a plugin's registration hook yields.

Each record is frozen and carries a ``name`` (lower-case, digits and dashes), a one-line
``summary``, a pydantic ``Params`` model (validated with ``extra="forbid"``) and a ``factory`` that
builds the component from validated params. The host fills in ``provider`` (the distribution that
registered it) when it collects the records.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

from pydantic import BaseModel, ConfigDict

NAME_PATTERN = re.compile(r"^[a-z][a-z0-9]*([-_][a-z0-9]+)*$")


class Params(BaseModel):
    """Base of every component's parameter model: unknown keys are errors."""

    # every number a user gives is finite (NaN and inf are refused at validation, naming the key)
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class NoParams(Params):
    """A component without parameters."""


@dataclass(frozen=True)
class ComponentSpec:
    """One registered component.

    Attributes
    ----------
    name: registered name, used in manifests (``"pd-hold"``).
    summary: one line for ``gaitstack components``.
    params: pydantic model of the component's parameters.
    factory: ``factory(params) -> component``.
    provider: distribution that registered it (filled in by the host).
    """

    kind: ClassVar[str] = "component"

    name: str
    summary: str
    factory: Callable[..., Any]
    params: type[Params] = NoParams
    provider: str = field(default="", compare=False)


@dataclass(frozen=True)
class ControllerSpec(ComponentSpec):
    """A controller: ``factory(params)`` returns an object with ``reset(robot, state)`` and
    ``compute(state, command) -> JointCommand`` (see :class:`gaitstack.controller.Controller`)."""

    kind: ClassVar[str] = "controller"


@dataclass(frozen=True)
class TerrainSpec(ComponentSpec):
    """A terrain feature: ``factory(params)`` returns a :class:`gaitstack.world.terrain.Terrain`."""

    kind: ClassVar[str] = "terrain"


@dataclass(frozen=True)
class TaskSpec(ComponentSpec):
    """A task: ``factory(params)`` returns a :class:`gaitstack.task.Task`."""

    kind: ClassVar[str] = "task"


@dataclass(frozen=True)
class GaitSpec(ComponentSpec):
    """A gait: ``factory(params)`` returns a gait table (for example
    :class:`gaitstack_mpc.gait_table.GaitTable`) that gait-driven controllers look up by name."""

    kind: ClassVar[str] = "gait"


@dataclass(frozen=True)
class PlannerSpec(ComponentSpec):
    """A global path planner: ``factory(params)`` returns an object with
    ``plan(grid, start_uv, goal_uv, rng)`` (see gaitstack-planner-rrt)."""

    kind: ClassVar[str] = "planner"


@dataclass(frozen=True)
class FollowerSpec(ComponentSpec):
    """A local planner that turns a global path into velocity commands."""

    kind: ClassVar[str] = "follower"


@dataclass(frozen=True)
class RetargeterSpec(ComponentSpec):
    """A motion retargeting method: ``factory(params)`` returns an object with
    ``retarget(clip, robot) -> result`` (see gaitstack-retarget)."""

    kind: ClassVar[str] = "retargeter"


@dataclass(frozen=True)
class RewardTermSpec(ComponentSpec):
    """A reward term: ``factory(params)`` returns ``term(batch) -> (B,)`` over a batch of environments
    (see gaitstack-rewards); ``default_weight`` is its weight when a table does not set one."""

    kind: ClassVar[str] = "reward_term"
    default_weight: float = 0.0


@dataclass(frozen=True)
class RewardMachineSpec(ComponentSpec):
    """A reward machine over contact propositions: ``factory(params)`` returns a
    :class:`gaitstack_reward_machines.reward_machine.RewardMachine`."""

    kind: ClassVar[str] = "reward_machine"


@dataclass(frozen=True)
class OptimizerSpec(ComponentSpec):
    """A derivative-free optimiser: ``factory(params, bounds, rng)`` returns an ask/tell optimiser
    (see gaitstack-evo)."""

    kind: ClassVar[str] = "optimizer"


@dataclass(frozen=True)
class SensorSpec(ComponentSpec):
    """A sensor: ``factory(params)`` returns a :class:`gaitstack.sensors.sensor.Sensor`, attached to the
    model while the world is built and read at its own rate during a run."""

    kind: ClassVar[str] = "sensor"


@dataclass(frozen=True)
class PerceptorSpec(ComponentSpec):
    """A perceptor: ``factory(params)`` returns an object with ``perceive(reading, camera) ->
    TerrainEstimate`` over one RGB-D reading (see gaitstack-perception)."""

    kind: ClassVar[str] = "perceptor"


@dataclass(frozen=True)
class SchedulerSpec(ComponentSpec):
    """A gait scheduler: ``factory(params)`` returns an object whose ``update(estimate, t)`` turns a
    stream of :class:`gaitstack.TerrainEstimate` into the gait to run (see gaitstack-scheduler)."""

    kind: ClassVar[str] = "scheduler"


@dataclass(frozen=True)
class LocalizerSpec(ComponentSpec):
    """A localiser: ``factory(params)`` returns an object with ``reset(context, state, grid_map)``,
    ``update(state, sensors)`` and ``estimate() -> (x, y, yaw)``: the robot's pose on a
    :class:`gaitstack.GridMap` from its own sensors and odometry (see gaitstack-localization)."""

    kind: ClassVar[str] = "localizer"


@dataclass(frozen=True)
class RobotSpec:
    """A robot folder: ``<folder>/<name>.xml`` (MJCF), ``robot.toml`` and ``README.md``."""

    kind: ClassVar[str] = "robot"

    name: str
    summary: str
    folder: Path
    provider: str = field(default="", compare=False)

    @property
    def params(self) -> type[Params]:
        from gaitstack.robot import RobotParams

        return RobotParams


SPEC_TYPES: dict[str, Any] = {
    "robots": RobotSpec,
    "terrains": TerrainSpec,
    "controllers": ControllerSpec,
    "tasks": TaskSpec,
    "gaits": GaitSpec,
    "planners": PlannerSpec,
    "followers": FollowerSpec,
    "retargeters": RetargeterSpec,
    "reward_terms": RewardTermSpec,
    "reward_machines": RewardMachineSpec,
    "optimizers": OptimizerSpec,
    "sensors": SensorSpec,
    "perceptors": PerceptorSpec,
    "schedulers": SchedulerSpec,
    "localizers": LocalizerSpec,
}
"""Registration hook suffix (``gaitstack_<kind>``) -> record type it yields."""
