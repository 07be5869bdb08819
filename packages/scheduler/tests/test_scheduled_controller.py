"""The scheduled controller in a run: a1, camera perception, convex-mpc gaits (renders: skips without GL)."""

from __future__ import annotations

from pathlib import Path

import gaitstack
import pytest

NO_GL = gaitstack.gl_context_error()
MANIFEST = Path(__file__).resolve().parents[3] / "integration" / "manifests" / "terrain-switch-a1.toml"


def test_a_gait_set_without_a_gait_the_scheduler_needs_fails_validation(tmp_path, capsys):
    from gaitstack.cli import main

    text = MANIFEST.read_text().replace(
        'crouch = { name = "convex-mpc", params = { gait = "trot", body_height = 0.24 } }\n', ""
    )
    path = tmp_path / "m.toml"
    path.write_text(text)
    assert main(["validate", str(path), "--no-build"]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "the gait set lacks ['crouch']" in err and "Traceback" not in err


def test_a_scheduler_without_a_camera_is_refused(tmp_path, capsys):
    from gaitstack.cli import main

    text = MANIFEST.read_text().replace('id = "head"', 'id = "front"')
    path = tmp_path / "m.toml"
    path.write_text(text)
    code = main(["run", str(path), "--out", str(tmp_path / "run"), "-q", "--set", "task.params.duration=1.5"])
    err = " ".join(capsys.readouterr().err.split())
    if NO_GL is not None:
        pytest.skip(NO_GL)
    assert code == 2 and "no reading from sensor 'head'" in err and "front" in err


@pytest.mark.slow
@pytest.mark.skipif(NO_GL is not None, reason=NO_GL or "")
def test_a1_switches_to_the_ramp_gait_before_the_ramp(tmp_path):
    """The course's first 12 s: a1 trots towards the 10 deg ramp (2.5 m ahead) and switches to the
    slope gait while the ramp's boundary is within 0.7 m, without falling."""
    result = gaitstack.run(gaitstack.load_manifest(MANIFEST, {"task.params.duration": 12.0}), out=tmp_path / "run")
    m = result.metrics
    assert not m["fell"]
    switches = m["controller"]["switches"]
    assert switches and switches[0]["to"] == "slope" and 0.0 < switches[0]["boundary_m"] < 0.7
    assert (tmp_path / "run" / "schedule.png").is_file()
    # judged against the course: the ramp met in its gait, switched to before the robot reached it
    assert switches[0]["correct"] and m["controller"]["false_switches"] == 0
    ramp = m["controller"]["terrains"][0]
    assert ramp["class"] == "slope" and ramp["gait"] == "slope" and 0.0 < ramp["before_m"] < 1.0
