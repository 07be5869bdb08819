"""Registers tasks ``tvae-dataset``, ``tvae-train``, ``tvae-latent-ppo`` and ``tvae-student``, controllers
``tvae-decoder`` and ``latent-policy``, sensors ``depth-rays`` and ``terrain-lidar`` and the ``gaitstack tvae dataset | train | latent-ppo | student`` commands."""

from __future__ import annotations

import gaitstack


@gaitstack.hookimpl
def gaitstack_tasks():
    from gaitstack_tvae.dataset_job import TrajectoryDatasetJob
    from gaitstack_tvae.dataset_params import TrajectoryDatasetParams
    from gaitstack_tvae.latent_ppo_job import LatentPPOJob, LatentPPOParams
    from gaitstack_tvae.student_dagger import StudentDAgger, StudentParams
    from gaitstack_tvae.tvae_training import TVAETraining, TVAETrainParams

    yield gaitstack.TaskSpec(
        "tvae-train",
        "Long job: the transformer VAE on a lifted trajectory data set; ONNX encoder and one decoder per gait",
        TVAETraining,
        TVAETrainParams,
    )
    yield gaitstack.TaskSpec(
        "tvae-latent-ppo",
        "Long job: latent-action PPO on the frozen TVAE (latent, auxiliary action, gait logit at 2 Hz); "
        "fixed-gait baselines by gait_mode",
        LatentPPOJob,
        LatentPPOParams,
    )
    yield gaitstack.TaskSpec(
        "tvae-student",
        "Long job: a student with onboard sensors (ray-cast depth, terrain lidar, proprioception, GRU) distilled "
        "from a latent-action teacher by DAgger",
        StudentDAgger,
        StudentParams,
    )
    yield gaitstack.TaskSpec(
        "tvae-dataset",
        "Long job: trot and bound trajectories of the sagittal single rigid body by successive OSQP QPs",
        TrajectoryDatasetJob,
        TrajectoryDatasetParams,
    )


@gaitstack.hookimpl
def gaitstack_controllers():
    from gaitstack_tvae.latent_policy_controller import LatentPolicyController, LatentPolicyParams
    from gaitstack_tvae.tvae_decoder_controller import TVAEDecoderController, TVAEDecoderParams

    yield gaitstack.ControllerSpec(
        "tvae-decoder",
        "A trained TVAE in closed loop: the encoder's mu of the last 3 proprioceptive frames, the gait's decoded torques + PD",
        TVAEDecoderController,
        TVAEDecoderParams,
    )
    yield gaitstack.ControllerSpec(
        "latent-policy",
        "A latent-action policy (tvae-latent-ppo): ONNX policy -> latent, auxiliary action and gait -> decoded torques + PD",
        LatentPolicyController,
        LatentPolicyParams,
    )


@gaitstack.hookimpl
def gaitstack_sensors():
    from gaitstack_tvae.onboard_sensors import (
        DepthRaysSensor,
        DepthRaysSensorParams,
        TerrainLidarSensor,
        TerrainLidarSensorParams,
    )

    yield gaitstack.SensorSpec(
        "depth-rays",
        "Ray-cast depth image (mj_multiRay), the TVAE student's 24 x 32 camera",
        DepthRaysSensor,
        DepthRaysSensorParams,
    )
    yield gaitstack.SensorSpec(
        "terrain-lidar",
        "Sagittal terrain lidar (mj_multiRay): terrain heights at 45 points 0.6-5 m ahead, the TVAE student's",
        TerrainLidarSensor,
        TerrainLidarSensorParams,
    )


@gaitstack.hookimpl
def gaitstack_cli(app):
    import typer
    from gaitstack import add_job_command

    group = typer.Typer(
        help="Action-pretrained gait skills: the trajectory data factory, the TVAE and latent-action PPO.",
        no_args_is_help=True,
    )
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
    add_job_command(
        group,
        "latent-ppo",
        ("tvae-latent-ppo",),
        "Train a latent-action policy on the frozen TVAE (task tvae-latent-ppo): progress, a checkpoint every "
        "checkpoint_every samples into state_dir, resume after a kill, a library entry for latent-policy.",
    )
    add_job_command(
        group,
        "student",
        ("tvae-student",),
        "Distil a student from a latent-action teacher by DAgger (task tvae-student): progress, a checkpoint every "
        "iteration, resume after a kill, student.onnx + student.json in the result folder.",
    )
    app.add_typer(group, name="tvae")
