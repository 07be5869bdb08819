"""The trajectory data set: its arrays, a killed job resumed to the same result, a folder of other
parameters refused, a data set made for another robot refused, and bad parameters explained."""

from __future__ import annotations

import json

import numpy as np
import pytest
from gaitstack import GaitstackError
from gaitstack_tvae.body_from_robot import robot_description, sagittal_body
from gaitstack_tvae.dataset_params import TrajectoryDatasetParams
from gaitstack_tvae.trajectory_dataset import ARRAYS, load_dataset, write_dataset
from pydantic import ValidationError

SMALL = TrajectoryDatasetParams(trot_trajectories=6, bound_trajectories=5, chunk=4, duration=0.5)


@pytest.fixture(scope="module")
def body():
    return sagittal_body(robot_description("a1"))


def test_a_small_data_set_holds_what_it_says(body, tmp_path):
    meta = write_dataset(SMALL, body, "a1", tmp_path)
    loaded_meta, data = load_dataset(tmp_path, robot="a1")
    assert loaded_meta == json.loads((tmp_path / "dataset.json").read_text()) == meta
    assert meta["trajectories"] == {"trot": 6, "bound": 5} and meta["unsolved"] == 0
    assert data["states"].shape == (11, 26, 6) and data["forces"].shape == (11, 25, 8)
    assert list(data["gait"]) == [0] * 6 + [1] * 5
    assert data["defect"].max() <= 1.5 * SMALL.tol  # the planner refines until its estimate is below tol
    uz = data["forces"][..., 1::2]
    assert (uz[~data["contact"]] == pytest.approx(0.0, abs=1e-4)) and (uz >= -1e-4).all()
    speed = data["spec"][:, 0]
    assert np.abs(data["states"][:, -5:, 3].mean(axis=1) - speed).max() < 0.25  # the gaits move as commanded


def test_a_killed_job_resumes_to_the_same_data_set(body, tmp_path):
    write_dataset(SMALL, body, "a1", tmp_path / "whole")
    part = tmp_path / "part"
    write_dataset(SMALL, body, "a1", part)
    (part / "chunks" / "chunk_0001.npz").unlink()  # as if killed while planning chunk 1
    (part / "trajectories.npz").unlink()
    calls = []
    write_dataset(SMALL, body, "a1", part, progress=lambda done, total: calls.append(done))
    _, a = load_dataset(tmp_path / "whole")
    _, b = load_dataset(part)
    for k in ARRAYS:
        assert np.array_equal(a[k], b[k]), k
    assert calls == [4, 8, 11]


def test_other_parameters_in_the_folder_and_another_robot_are_refused(body, tmp_path):
    write_dataset(SMALL, body, "a1", tmp_path)
    other = SMALL.model_copy(update={"seed": 1})
    with pytest.raises(GaitstackError, match="holds chunks of a data set with other parameters.*--fresh"):
        write_dataset(other, body, "a1", tmp_path)
    write_dataset(other, body, "a1", tmp_path, resume=False)  # --fresh starts over
    with pytest.raises(GaitstackError, match="made for robot 'a1', not 'aliengo'"):
        load_dataset(tmp_path, robot="aliengo")
    with pytest.raises(GaitstackError, match="is not a trajectory data set"):
        load_dataset(tmp_path / "chunks")


@pytest.mark.parametrize(
    ("update", "message"),
    [
        ({"trot_trajectories": 0, "bound_trajectories": 0}, "would be empty"),
        ({"height": (0.3, 0.2)}, "height range"),
        ({"duration": 0.51}, "not a whole number of steps"),
        ({"trot": {"speed": (1.0, 0.0), "period": (0.3, 0.4), "duty": (0.5, 0.6), "q_weights": (1,) * 6}}, "reversed"),
        ({"bound": {"speed": (0.5, 1.0), "period": (0.3, 0.4), "duty": (0.5, 1.2), "q_weights": (1,) * 6}}, "inside"),
    ],
)
def test_bad_parameters_say_what_is_wrong(update, message):
    with pytest.raises(ValidationError, match=message):
        TrajectoryDatasetParams(**{**SMALL.model_dump(), **update})
