"""The TVAE: its loss falls on a small set, a resumed training is the same run, the exported ONNX models
are the torch ones, and a data set for another robot or a decoder for a gait the data set lacks are
refused with errors naming both."""

from __future__ import annotations

import json

import numpy as np
import pytest
from gaitstack import GaitstackError, api
from gaitstack_tvae.body_from_robot import robot_description, sagittal_body
from gaitstack_tvae.dataset_params import TrajectoryDatasetParams
from gaitstack_tvae.robot_lift import robot_lift
from gaitstack_tvae.trajectory_dataset import write_dataset

TINY = "d_model = 24\nnhead = 3\nlayers = 1\nfeedforward = 32\nlatent = 4\ndecoder_hidden = 32\nbatch = 64\n"


@pytest.fixture(scope="module")
def lifted(tmp_path_factory):
    """Two small lifted data sets: both gaits, and trot only."""
    robot = robot_description("a1")
    body, lift = sagittal_body(robot), robot_lift(robot)
    folder = tmp_path_factory.mktemp("data")
    both = TrajectoryDatasetParams(trot_trajectories=8, bound_trajectories=8, duration=0.5, chunk=16)
    write_dataset(both, body, "a1", folder / "both", lift=lift)
    trot = both.model_copy(update={"bound_trajectories": 0})
    write_dataset(trot, body, "a1", folder / "trot", lift=lift)
    return folder


def _manifest(tmp_path, dataset, robot="a1", extra="", samples=6400):
    path = tmp_path / "tvae.toml"
    path.write_text(
        f'name = "tvae-test"\n[robot]\nname = "{robot}"\n[controller]\nname = "pd-hold"\n[task]\nname = "tvae-train"\n'
        f'[task.params]\ndataset = "{dataset}"\ntotal_samples = {samples}\neval_every = {samples // 4}\n{TINY}{extra}'
    )
    return path


def test_the_loss_falls_on_a_small_set(lifted, tmp_path):
    """Torques are normalised, so predicting their mean scores a normalised MSE of 1."""
    api.run_job(_manifest(tmp_path, lifted / "both", samples=25600, extra="export = false\n"), out=tmp_path / "out")
    history = json.loads((tmp_path / "out" / "checkpoint" / "state.json").read_text())["history"]
    assert [h["samples"] for h in history] == [6400, 12800, 19200, 25600]
    assert history[-1]["validation_nmse"] < min(0.6, history[0]["validation_nmse"])


@pytest.mark.slow
def test_the_exported_onnx_models_are_the_torch_ones(lifted, tmp_path):
    metrics = api.run_job(_manifest(tmp_path, lifted / "both", samples=640), out=tmp_path / "out")
    record = json.loads((tmp_path / "out" / "tvae.json").read_text())
    assert record["onnx_vs_torch"] <= 1e-5 and metrics["onnx_vs_torch"] == record["onnx_vs_torch"]
    assert record["masked_inputs"]  # roll, yaw and sideways channels the 2D data never excites
    for name in ("encoder.onnx", "decoder_trot.onnx", "decoder_bound.onnx", "normaliser.npz", "normaliser.json"):
        assert (tmp_path / "out" / name).is_file()


def test_a_resumed_training_continues_the_same_run(lifted, tmp_path):
    from safetensors.numpy import load_file

    manifest = _manifest(tmp_path, lifted / "both", extra="export = false\n")
    api.run_job(manifest, out=tmp_path / "whole")
    paused = api.run_job(manifest, out=tmp_path / "part", overrides={"task.params.pause_at": 3200})
    assert paused["paused"] and paused["samples"] == 3200
    api.run_job(manifest, out=tmp_path / "part")  # the same command, resumed
    a = load_file(tmp_path / "whole" / "checkpoint" / "model.safetensors")
    b = load_file(tmp_path / "part" / "checkpoint" / "model.safetensors")
    assert all(np.array_equal(a[k], b[k]) for k in a)
    history = json.loads((tmp_path / "part" / "checkpoint" / "state.json").read_text())["history"]
    assert [h["samples"] for h in history] == [1600, 3200, 4800, 6400]


def test_another_robots_data_set_and_a_missing_gait_are_refused(lifted, tmp_path):
    with pytest.raises(GaitstackError, match="made for robot 'a1', not 'aliengo'"):
        api.run_job(_manifest(tmp_path, lifted / "both", robot="aliengo"), out=tmp_path / "a")
    with pytest.raises(GaitstackError, match="decoder for gait 'bound'.* has no 'bound' trajectories .*\\['trot'\\]"):
        api.run_job(_manifest(tmp_path, lifted / "trot"), out=tmp_path / "b")


@pytest.mark.slow
def test_the_decoder_controller_runs_a_trained_model_and_refuses_a_mismatch(lifted, tmp_path):
    import gaitstack

    api.run_job(_manifest(tmp_path, lifted / "both", samples=640), out=tmp_path / "model")
    text = (
        'name = "decoder-test"\n[run]\nphysics_dt = 0.002\ncontrol_dt = 0.02\n[robot]\nname = "a1"\n'
        f'[controller]\nname = "tvae-decoder"\nparams = {{ model = "{tmp_path / "model"}", gait = "trot" }}\n'
        '[task]\nname = "stand"\nparams = { duration = 1.0, max_drift = 10.0, height_tolerance = 1.0 }\n'
    )
    path = tmp_path / "decoder.toml"
    path.write_text(text)
    result = gaitstack.build(gaitstack.load_manifest(path)).run(write=False)
    assert result.metrics["duration_s"] == pytest.approx(1.0, abs=0.03)
    decoded = np.array(result.recording.extra["tau_decoded"])
    assert decoded.shape[1] == 12 and np.abs(decoded).max() > 0.0
    path.write_text(text.replace("control_dt = 0.02", "control_dt = 0.006"))
    with pytest.raises(GaitstackError, match="frames are 0.02 s apart.*control period 0.006 s does not divide"):
        gaitstack.build(gaitstack.load_manifest(path)).run(write=False)
    path.write_text(text.replace('gait = "trot"', 'gait = "gallop"'))
    with pytest.raises(GaitstackError, match="no decoder for gait 'gallop'"):
        gaitstack.build(gaitstack.load_manifest(path)).run(write=False)
