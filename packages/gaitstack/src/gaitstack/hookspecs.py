"""Hook specifications: the whole plugin surface of gaitstack.

Registration hooks are named ``gaitstack_<plural noun>()`` and yield (or return an iterable of)
spec records from :mod:`gaitstack.specs`. Lifecycle hooks are few and called with keywords.
A plugin is a module of ``@gaitstack.hookimpl`` functions named in the ``gaitstack`` entry-point group.

Each registration hook's docstring holds a complete example plugin that runs as written (the core's
tests execute every one, register it and build what it registers). A ``@gaitstack.hookimpl`` whose
name matches no hook here (``gaitstack_controler``) fails that plugin's registration: ``gaitstack
plugins`` lists it as failed, with the nearest hook name.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import pluggy

from gaitstack.specs import (
    ControllerSpec,
    FollowerSpec,
    GaitSpec,
    LocalizerSpec,
    OptimizerSpec,
    PerceptorSpec,
    PlannerSpec,
    RetargeterSpec,
    RewardMachineSpec,
    RewardTermSpec,
    RobotSpec,
    SchedulerSpec,
    SensorSpec,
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
            # the folder holds my-dog.xml (MJCF), robot.toml and README.md
            yield gaitstack.RobotSpec("my-dog", "My 12-DoF dog", Path(__file__).parent / "my-dog")
    """


@hookspec
def gaitstack_terrains() -> Iterable[TerrainSpec]:
    """Register terrain features that the world builder adds to the MuJoCo model.

    Example plugin::

        import gaitstack
        from pydantic import Field

        class PillarParams(gaitstack.Params):
            x: float = Field(2.0, description="position along x [m]")

        class Pillar(gaitstack.Terrain):
            name = "pillar"

            def __init__(self, params: PillarParams):
                self.p = params

            def add_to(self, spec, rng, prefix):
                gaitstack.add_static_box(spec, f"{prefix}pillar", (self.p.x, 0.0, 0.5), (0.1, 0.1, 0.5), mu=1.0)

        @gaitstack.hookimpl
        def gaitstack_terrains():
            yield gaitstack.TerrainSpec("pillar", "A pillar on the x axis", factory=Pillar, params=PillarParams)
    """


@hookspec
def gaitstack_controllers() -> Iterable[ControllerSpec]:
    """Register controllers that turn a robot state and a velocity command into a joint command.

    Example plugin::

        import numpy as np

        import gaitstack

        class Limp(gaitstack.Controller):
            # No stiffness, no torque: the robot collapses.

            def compute(self, state, command):
                zeros = np.zeros_like(state.q)
                return gaitstack.JointCommand(state.q, zeros, zeros, zeros, zeros)

        @gaitstack.hookimpl
        def gaitstack_controllers():
            yield gaitstack.ControllerSpec("limp", "Zero torque", factory=lambda p: Limp())
    """


@hookspec
def gaitstack_tasks() -> Iterable[TaskSpec]:
    """Register tasks: they give the command, decide termination and success, and add metrics.

    Example plugin::

        import gaitstack
        from pydantic import Field

        class HoldParams(gaitstack.Params):
            duration: float = Field(2.0, gt=0, description="[s]")

        class Hold(gaitstack.Task):
            # Zero command; success if the robot is still up.

            def __init__(self, params: HoldParams):
                self.duration = params.duration

            def command(self, state):
                return gaitstack.VelocityCommand()

            def evaluate(self, recording, fell, metrics):
                return {"success": not fell}

        @gaitstack.hookimpl
        def gaitstack_tasks():
            yield gaitstack.TaskSpec("hold", "Stand still", factory=Hold, params=HoldParams)
    """


@hookspec
def gaitstack_gaits() -> Iterable[GaitSpec]:
    """Register gaits (contact schedules) that gait-driven controllers such as ``convex-mpc`` load by name.

    Example plugin::

        import gaitstack
        from gaitstack_mpc.gait_table import GaitTable  # the gait type convex-mpc reads (gaitstack-mpc)

        AMBLE = GaitTable(name="amble", description="4-beat amble", stance_duration=(0.3, 0.3, 0.3, 0.3),
                          duty_factor=(0.75, 0.75, 0.75, 0.75), init_phase_full_cycle=(0.0, 0.5, 0.25, 0.75),
                          initial_leg_state=("stance", "stance", "stance", "stance"))

        @gaitstack.hookimpl
        def gaitstack_gaits():
            yield gaitstack.GaitSpec("amble", AMBLE.description, factory=lambda p: AMBLE)
    """


@hookspec
def gaitstack_planners() -> Iterable[PlannerSpec]:
    """Register global path planners (looked up by name, e.g. by the ``navigate`` task).

    Example plugin::

        import gaitstack
        from gaitstack_planner_rrt.rrt_connect import RRTConnect  # the planner types (gaitstack-planner-rrt)
        from gaitstack_planner_rrt.rrt_params import RRTParams

        class CoarseParams(RRTParams):
            step_length: float = 20.0  # twice the default extension step [cells]

        @gaitstack.hookimpl
        def gaitstack_planners():
            yield gaitstack.PlannerSpec("rrt-connect-coarse", "RRT-Connect, long steps", factory=RRTConnect,
                                        params=CoarseParams)
    """


@hookspec
def gaitstack_followers() -> Iterable[FollowerSpec]:
    """Register local planners that follow a global path with velocity commands.

    Example plugin::

        import gaitstack
        from gaitstack_planner_rrt.dwa import DWA, DWAParams  # the follower types (gaitstack-planner-rrt)

        class CautiousParams(DWAParams):
            v_max: float = 0.25  # [m/s]

        @gaitstack.hookimpl
        def gaitstack_followers():
            yield gaitstack.FollowerSpec("dwa-cautious", "DWA at walking pace", factory=DWA, params=CautiousParams)
    """


@hookspec
def gaitstack_retargeters() -> Iterable[RetargeterSpec]:
    """Register motion retargeting methods (clip -> robot reference).

    Example plugin::

        import gaitstack
        from gaitstack_retarget.retargeters import JointMapParams, joint_map_retargeter  # (gaitstack-retarget)

        @gaitstack.hookimpl
        def gaitstack_retargeters():
            yield gaitstack.RetargeterSpec("joint-map-copy", "The joint map under a second name",
                                           factory=joint_map_retargeter, params=JointMapParams)
    """


@hookspec
def gaitstack_reward_terms() -> Iterable[RewardTermSpec]:
    """Register reward terms: small named functions over a batch of environments.

    Example plugin::

        import gaitstack

        @gaitstack.hookimpl
        def gaitstack_reward_terms():
            # factory(params) -> term(batch) -> (B,) values, batch a gaitstack_rewards RewardBatch
            yield gaitstack.RewardTermSpec("alive", "1 per step", factory=lambda p: lambda b: b.ones(),
                                           default_weight=1.0)
    """


@hookspec
def gaitstack_reward_machines() -> Iterable[RewardMachineSpec]:
    """Register reward machines (automata over foot-contact propositions that teach a contact pattern).

    Example plugin::

        import gaitstack
        from gaitstack_reward_machines.reward_machine import MachineFile, RewardMachine  # (gaitstack-reward-machines)

        HOP = {"name": "hop", "propositions": ["L", "R"], "states": ["down", "up"], "initial": "down",
               "transitions": [{"from": "down", "to": "up", "when": "not L and not R", "reward": 1.0},
                               {"from": "up", "to": "down", "when": "L and R", "reward": 1.0}]}

        @gaitstack.hookimpl
        def gaitstack_reward_machines():
            yield gaitstack.RewardMachineSpec("hop", "Both feet leave and land together",
                                              factory=lambda p: RewardMachine.from_spec(MachineFile.model_validate(HOP)))
    """


@hookspec
def gaitstack_sensors() -> Iterable[SensorSpec]:
    """Register sensors (cameras, lidars, IMUs): attached to the model as the world is built, read at
    their own rate; readings reach controllers and tasks as ``context.sensors[id]``.

    Example plugin::

        import numpy as np
        from pydantic import Field

        import gaitstack


        class HeightParams(gaitstack.Params):
            rate_hz: float = Field(50.0, gt=0, description="readings per second [Hz]")


        class BaseHeight(gaitstack.Sensor):
            \"\"\"The base's height above z = 0 [m], with no noise.\"\"\"

            def __init__(self, params):
                self.rate_hz = params.rate_hz

            def read(self, world, data):
                return {"height": np.array(data.xpos[world.indices.base_body, 2]), "t": np.array(data.time)}


        @gaitstack.hookimpl
        def gaitstack_sensors():
            yield gaitstack.SensorSpec("base-height", "Height of the base [m]", factory=BaseHeight, params=HeightParams)
    """


@hookspec
def gaitstack_perceptors() -> Iterable[PerceptorSpec]:
    """Register perceptors: from one RGB-D reading (``rgb``, ``depth``, camera pose and intrinsics) to a
    :class:`gaitstack.TerrainEstimate` (class, confidence, boundary distance, passable region).

    Example plugin::

        import numpy as np

        import gaitstack


        class NearWall:
            \"\"\"Calls anything closer than 0.5 m in the middle of the image a wall.\"\"\"

            def perceive(self, reading, camera=None):
                depth = reading["depth"]
                h, w = depth.shape
                near = float(np.nanmedian(depth[h // 3 : 2 * h // 3, w // 3 : 2 * w // 3]))
                return gaitstack.TerrainEstimate(label="wall" if near < 0.5 else "flat", confidence=0.5)


        @gaitstack.hookimpl
        def gaitstack_perceptors():
            yield gaitstack.PerceptorSpec("near-wall", "A wall closer than 0.5 m ahead", factory=lambda p: NearWall())
    """


@hookspec
def gaitstack_schedulers() -> Iterable[SchedulerSpec]:
    """Register gait schedulers: from the terrain perception sees to the gait to run.

    Example plugin::

        import gaitstack


        class StairsOnly:
            \"\"\"Stair gait as soon as stairs are seen with confidence, walk otherwise.\"\"\"

            def update(self, estimate, t):
                return "stairs" if estimate.label == "stairs" and estimate.confidence > 0.5 else "walk"


        @gaitstack.hookimpl
        def gaitstack_schedulers():
            yield gaitstack.SchedulerSpec("stairs-only", "Stairs when seen, walk otherwise", factory=lambda p: StairsOnly())
    """


@hookspec
def gaitstack_localizers() -> Iterable[LocalizerSpec]:
    """Register localisers: the robot's pose (x, y, yaw) on a :class:`gaitstack.GridMap` from its own
    sensors (``sensors``: the latest reading of each, by id) and the robot state's odometry. A task
    such as ``navigate`` calls ``reset(context, state, grid_map)`` once, ``update(state, sensors)``
    every control tick and acts on ``estimate()``.

    Example plugin::

        import numpy as np

        import gaitstack


        class DeadReckoning:
            \"\"\"Integrates the base velocity from where the robot started (no sensor used).\"\"\"

            def reset(self, context, state, grid_map):
                self.pose = np.array([*state.base_pos[:2], state.rpy[2]])
                self.t = state.t

            def update(self, state, sensors):
                dt, self.t = state.t - self.t, state.t
                self.pose[:2] += dt * state.base_lin_vel[:2]
                self.pose[2] = state.rpy[2]

            def estimate(self):
                return self.pose.copy()


        @gaitstack.hookimpl
        def gaitstack_localizers():
            yield gaitstack.LocalizerSpec("dead-reckoning", "Integrated base velocity", factory=lambda p: DeadReckoning())
    """


@hookspec
def gaitstack_optimizers() -> Iterable[OptimizerSpec]:
    """Register derivative-free optimisers with the ask/tell interface of gaitstack-evo.

    Example plugin::

        import numpy as np

        import gaitstack
        from pydantic import Field

        class HillParams(gaitstack.Params):
            step: float = Field(0.1, gt=0, description="mutation std, fraction of each gene's range")

        class HillClimber:
            # (1+1) hill climbing: one candidate per ask, kept when it is better.

            def __init__(self, params, bounds, rng):
                self.p, self.bounds, self.rng = params, bounds, rng
                self.best_x, self.best_cost, self.done = (bounds.lower + bounds.upper) / 2, np.inf, False

            def ask(self):
                span = self.bounds.upper - self.bounds.lower
                x = self.best_x + self.rng.normal(0.0, self.p.step, span.shape) * span
                return np.clip(x, self.bounds.lower, self.bounds.upper)[None, :]

            def tell(self, xs, costs):
                if costs[0] < self.best_cost:
                    self.best_x, self.best_cost = np.array(xs[0]), float(costs[0])

        @gaitstack.hookimpl
        def gaitstack_optimizers():
            # factory(params, bounds, rng) -> an ask/tell optimiser (gaitstack-evo calls it)
            yield gaitstack.OptimizerSpec("hill", "(1+1) hill climber", factory=HillClimber, params=HillParams)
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
