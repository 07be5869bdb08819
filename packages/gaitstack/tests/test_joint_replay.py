from __future__ import annotations

import numpy as np
import pytest
from gaitstack import api
from gaitstack.errors import GaitstackError


def write_trajectory(path, fps=100.0, seconds=2.0):
    t = np.arange(int(fps * seconds)) / fps
    names = np.array(["FR_hip", "FL_hip"])
    q = np.stack([0.5 + 0.2 * np.sin(2 * np.pi * t), 0.5 - 0.2 * np.sin(2 * np.pi * t)], axis=1)
    np.savez(path, joint_names=names, q=q, fps=fps)
    return t, q


@pytest.mark.parametrize("fmt", ["npz", "csv"])
def test_joint_replay_tracks_the_file(testbot, manifest_text, tmp_path, fmt):
    t, q = write_trajectory(tmp_path / "traj.npz")
    path = tmp_path / f"traj.{fmt}"
    if fmt == "csv":
        np.savetxt(path, np.column_stack([t, q]), delimiter=",", header="t,FR_hip,FL_hip", comments="")
    text = manifest_text(controller="joint-replay", duration=2.0).replace(
        'name = "joint-replay"', f'name = "joint-replay"\nparams = {{ file = "{path}" }}'
    )
    result = api.run(api.loads_manifest(text), write=False)
    rec = result.recording
    assert not result.fell
    col = rec.joint_names.index("FR_hip")
    reference = np.interp(rec.t, t, q[:, 0])
    assert np.allclose(rec.q_ref[:, col], reference, atol=1e-9)
    late = rec.t > 0.5
    # PD (kp 40) on a loaded leg follows the 1 Hz sine with some lag: close, and in phase
    assert np.abs(rec.q[late, col] - reference[late]).mean() < 0.1
    assert np.corrcoef(rec.q[late, col], reference[late])[0, 1] > 0.8
    knee = rec.joint_names.index("FR_knee")
    assert np.allclose(rec.q_ref[:, knee], -1.0)  # joints the file does not name hold the stand pose


def test_missing_trajectory_file_is_a_manifest_error(testbot, manifest_text, tmp_path):
    text = manifest_text(controller="joint-replay").replace(
        'name = "joint-replay"', f'name = "joint-replay"\nparams = {{ file = "{tmp_path}/none.npz" }}'
    )
    with pytest.raises(GaitstackError, match="controller.params.file.*does not exist"):
        api.loads_manifest(text)


def test_unknown_joint_in_file_is_named(testbot, manifest_text, tmp_path):
    np.savez(tmp_path / "bad.npz", joint_names=np.array(["FR_hipp"]), q=np.zeros((5, 1)), fps=10.0)
    text = manifest_text(controller="joint-replay").replace(
        'name = "joint-replay"', f'name = "joint-replay"\nparams = {{ file = "{tmp_path}/bad.npz" }}'
    )
    with pytest.raises(GaitstackError, match="Did you mean 'FR_hip'"):
        api.run(api.loads_manifest(text), write=False)
