"""Hook specifications: the whole plugin surface of gaitstack.

Registration hooks are named ``gaitstack_<plural noun>()`` and yield (or return an iterable of)
spec records from :mod:`gaitstack.specs`. Lifecycle hooks are few and called with keywords.
A plugin is a module of ``@gaitstack.hookimpl`` functions named in the ``gaitstack`` entry-point group.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import pluggy

from gaitstack.specs import (
    ControllerSpec,
    FollowerSpec,
    GaitSpec,
    OptimizerSpec,
    PlannerSpec,
    RetargeterSpec,
    RewardMachineSpec,
    RewardTermSpec,
    RobotSpec,
    TaskSpec,
    TerrainSpec,
)

if TYPE_CHECKING:
    import typer

    from gaitstack.stack import RunResult, Stack

PROJECT = "gaitstack"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


@hookspec
def gaitstack_robots() -> Iterable[RobotSpec]:
    """Register robot folders.

    Example plugin::

        from pathlib import Path
        import gaitstack

        @gaitstack.hookimpl
        def gaitstack_robots():
            yield gaitstack.RobotSpec("my-dog", "My 12-DoF dog", Path(__file__).parent / "my-dog")
    """


@hookspec
def gaitstack_terrains() -> Iterable[TerrainSpec]:
    """Register terrain features that the world builder adds to the MuJoCo model.

    Example plugin::

        import gaitstack
        from gaitstack.world.terrain import Terrain

        @gaitstack.hookimpl
        def gaitstack_terrains():
            yield gaitstack.TerrainSpec("pillar", "A pillar at (2, 0)", factory=lambda p: Pillar())
    """


@hookspec
def gaitstack_controllers() -> Iterable[ControllerSpec]:
    """Register controllers that turn a robot state and a velocity command into a joint command.

    Example plugin::

        import gaitstack

        @gaitstack.hookimpl
        def gaitstack_controllers():
            yield gaitstack.ControllerSpec("limp", "Zero torque", factory=lambda p: Limp(), params=LimpParams)
    """


@hookspec
def gaitstack_tasks() -> Iterable[TaskSpec]:
    """Register tasks: they give the command, decide termination and success, and add metrics.

    Example plugin::

        import gaitstack

        @gaitstack.hookimpl
        def gaitstack_tasks():
            yield gaitstack.TaskSpec("jump", "Jump once", factory=lambda p: Jump(p), params=JumpParams)
    """


@hookspec
def gaitstack_gaits() -> Iterable[GaitSpec]:
    """Register gaits (contact schedules) that gait-driven controllers such as ``convex-mpc`` load by name.

    Example plugin::

        import gaitstack
        from gaitstack_mpc.gait_table import GaitTable

        @gaitstack.hookimpl
        def gaitstack_gaits():
            yield gaitstack.GaitSpec("amble", "4-beat amble", factory=lambda p: GaitTable.from_file(AMBLE))
    """


@hookspec
def gaitstack_planners() -> Iterable[PlannerSpec]:
    """Register global path planners (looked up by name, e.g. by the ``navigate`` task).

    Example plugin::

        import gaitstack

        @gaitstack.hookimpl
        def gaitstack_planners():
            yield gaitstack.PlannerSpec("prm", "Probabilistic roadmap", factory=PRM, params=PRMParams)
    """


@hookspec
def gaitstack_followers() -> Iterable[FollowerSpec]:
    """Register local planners that follow a global path with velocity commands.

    Example plugin::

        import gaitstack

        @gaitstack.hookimpl
        def gaitstack_followers():
            yield gaitstack.FollowerSpec("pure-pursuit", "Pure pursuit", factory=PurePursuit, params=PPParams)
    """


@hookspec
def gaitstack_retargeters() -> Iterable[RetargeterSpec]:
    """Register motion retargeting methods (clip -> robot reference).

    Example plugin::

        import gaitstack

        @gaitstack.hookimpl
        def gaitstack_retargeters():
            yield gaitstack.RetargeterSpec("copy", "Copy joint angles", factory=Copy, params=CopyParams)
    """


@hookspec
def gaitstack_reward_terms() -> Iterable[RewardTermSpec]:
    """Register reward terms: small named functions over a batch of environments.

    Example plugin::

        import gaitstack

        @gaitstack.hookimpl
        def gaitstack_reward_terms():
            yield gaitstack.RewardTermSpec("alive", "1 per step", factory=lambda p: lambda b: b.ones(), default_weight=1.0)
    """


@hookspec
def gaitstack_reward_machines() -> Iterable[RewardMachineSpec]:
    """Register reward machines (automata over foot-contact propositions that teach a contact pattern).

    Example plugin::

        import gaitstack
        from gaitstack_reward_machines.reward_machine import RewardMachine

        @gaitstack.hookimpl
        def gaitstack_reward_machines():
            yield gaitstack.RewardMachineSpec("amble", "4-beat", factory=lambda p: RewardMachine.from_file(AMBLE))
    """


@hookspec
def gaitstack_optimizers() -> Iterable[OptimizerSpec]:
    """Register derivative-free optimisers with the ask/tell interface of gaitstack-evo.

    Example plugin::

        import gaitstack

        @gaitstack.hookimpl
        def gaitstack_optimizers():
            yield gaitstack.OptimizerSpec("pso", "Particle swarm", factory=PSO, params=PSOParams)
    """


@hookspec
def gaitstack_cli(app: typer.Typer) -> None:
    """Add subcommands to the ``gaitstack`` CLI: ``@app.command("plan") def plan(...): ...``."""


@hookspec
def gaitstack_stack_assembled(stack: Stack) -> None:
    """Called once the stack is built from a manifest, before any physics step."""


@hookspec
def gaitstack_before_run(stack: Stack, run_dir: Any) -> None:
    """Called right before the run loop starts; ``run_dir`` is a Path or None (no folder)."""


@hookspec
def gaitstack_after_run(stack: Stack, result: RunResult) -> None:
    """Called after the run loop ends and metrics are computed, before the run folder is closed."""
