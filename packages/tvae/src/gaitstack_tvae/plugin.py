"""Registers tasks ``tvae-dataset`` and ``tvae-train``, controller ``tvae-decoder`` and the ``gaitstack tvae dataset | train`` commands."""

from __future__ import annotations

import gaitstack


@gaitstack.hookimpl
def gaitstack_tasks():
    from gaitstack_tvae.dataset_job import TrajectoryDatasetJob
    from gaitstack_tvae.dataset_params import TrajectoryDatasetParams
    from gaitstack_tvae.tvae_training import TVAETraining, TVAETrainParams

    yield gaitstack.TaskSpec(
        "tvae-train",
        "Long job: the transformer VAE on a lifted trajectory data set; ONNX encoder and one decoder per gait",
        TVAETraining,
        TVAETrainParams,
    )
    yield gaitstack.TaskSpec(
        "tvae-dataset",
        "Long job: trot and bound trajectories of the sagittal single rigid body by successive OSQP QPs",
        TrajectoryDatasetJob,
        TrajectoryDatasetParams,
    )


@gaitstack.hookimpl
def gaitstack_controllers():
    from gaitstack_tvae.tvae_decoder_controller import TVAEDecoderController, TVAEDecoderParams

    yield gaitstack.ControllerSpec(
        "tvae-decoder",
        "A trained TVAE in closed loop: the encoder's mu of the last 3 proprioceptive frames, the gait's decoded torques + PD",
        TVAEDecoderController,
        TVAEDecoderParams,
    )


@gaitstack.hookimpl
def gaitstack_cli(app):
    import typer
    from gaitstack import add_job_command

    group = typer.Typer(help="Action-pretrained gait skills: the trajectory data factory.", no_args_is_help=True)
    add_job_command(
        group,
        "dataset",
        ("tvae-dataset",),
        "Plan the trajectory data set (task tvae-dataset): progress, a chunk file every `chunk` trajectories, "
        "resume after a kill, trajectories.npz + dataset.json in the result folder.",
    )
    add_job_command(
        group,
        "train",
        ("tvae-train",),
        "Train the TVAE (task tvae-train): progress, a checkpoint every eval_every samples, resume after a kill, "
        "ONNX encoder and decoders + tvae.json in the result folder.",
    )
    app.add_typer(group, name="tvae")
