"""Registers the ``primitive`` controller, the ``train-primitive`` task and the ``gaitstack train``
and ``gaitstack eval`` commands."""

from __future__ import annotations

import gaitstack


@gaitstack.hookimpl
def gaitstack_controllers():
    from gaitstack_primitives.primitive_controller import PrimitiveController, PrimitiveParams

    yield gaitstack.ControllerSpec(
        "primitive",
        "A trained gait primitive from the gait library (ONNX policy)",
        PrimitiveController,
        PrimitiveParams,
    )


@gaitstack.hookimpl
def gaitstack_tasks():
    from gaitstack_primitives.train_job import TrainPrimitive, TrainPrimitiveParams

    yield gaitstack.TaskSpec(
        "train-primitive",
        "Long job: train a gait primitive with PPO (stable-baselines3)",
        TrainPrimitive,
        TrainPrimitiveParams,
    )


@gaitstack.hookimpl
def gaitstack_cli(app):
    from gaitstack import add_job_command

    from gaitstack_primitives.eval_cli import add_eval_command
    from gaitstack_primitives.library_cli import add_library_commands

    add_job_command(
        app,
        "train",
        ("train-primitive",),
        "Train a gait primitive (task train-primitive): progress, "
        "TensorBoard, atomic checkpoints, resume after a kill; writes it into the gait library.",
    )
    add_eval_command(app)
    add_library_commands(app)


@gaitstack.hookimpl
def gaitstack_terrains():
    from gaitstack_primitives.curriculum_grid import CurriculumGrid, CurriculumGridParams

    yield gaitstack.TerrainSpec(
        "curriculum-grid",
        "Tiles of flat, rough, sloped and stepped ground in difficulty levels, for a terrain curriculum",
        CurriculumGrid,
        CurriculumGridParams,
    )
