"""lidar-2d: ranges on a box at a known distance, the robot's own geoms excluded, noise, bad input."""

from __future__ import annotations

import math

import gaitstack
import numpy as np
import pytest


def manifest(params: str = "", box_x: float = 2.0, extra: str = "") -> str:
    return f"""name = "lidar"
[robot]
name = "a1"
[world]
terrain = [{{ name = "flat" }}, {{ name = "box", params = {{ position = [{box_x}, 0.0], size = [0.2, 4.0, 1.0] }} }}]
[controller]
name = "pd-hold"
[task]
name = "stand"
params = {{ duration = 0.3 }}
[[sensors]]
name = "lidar-2d"
id = "scan"
params = {{ {params} }}
{extra}"""


def scan(params: str = "", box_x: float = 2.0):
    result = gaitstack.run(gaitstack.loads_manifest(manifest(params, box_x)), write=False)
    return result.sensor_log["scan"][0]


def test_a_wall_at_a_known_distance():
    """A wall 2 m ahead (its face at 1.9 m from the world origin): the forward beam reads the face
    minus the mount's x, the beams at angle a read that / cos(a) while they hit it."""
    reading = scan("range_sigma = 0.0, record_hz = 10.0")
    angles, ranges = reading["angles"].astype(float), reading["ranges"].astype(float)
    mount_x = reading["pose"][0]
    expected = (1.9 - mount_x) / np.cos(angles)
    front = np.abs(angles) < math.radians(40)
    assert np.allclose(ranges[front], expected[front], atol=2e-3)
    assert len(angles) == 1081 and angles[0] == pytest.approx(-math.radians(135), abs=1e-6)


def test_the_robot_does_not_see_itself():
    """Mounted low between the legs, the beams that cross a leg read no return, never the leg."""
    reading = scan("range_sigma = 0.0, mount_position = [0.0, 0.0, -0.15]")
    ranges = reading["ranges"]
    assert np.all(~np.isfinite(ranges) | (ranges > 0.3))  # nothing of the robot (within 0.3 m) is reported


def test_noise_and_dropout():
    clean = scan("range_sigma = 0.0")["ranges"]
    noisy = scan("range_sigma = 0.02, dropout = 0.1")["ranges"]
    both = np.isfinite(clean) & np.isfinite(noisy)
    assert 0.01 < float(np.std(noisy[both] - clean[both])) < 0.03
    returns = np.isfinite(clean)
    assert 0.05 < float((returns & ~np.isfinite(noisy)).sum() / returns.sum()) < 0.15


@pytest.mark.parametrize(
    "params, message",
    [
        ("range_min = 5.0, range_max = 2.0", "range_min (5.0 m) must be below range_max (2.0 m)"),
        ("resolution = 0.0", "sensors[0].params.resolution"),
        ('mount_body = "antenna"', "mount body 'antenna' is not in robot 'a1'"),
        ("fov = 0", "sensors[0].params.fov"),
    ],
)
def test_bad_scanner_parameters_are_named(tmp_path, capsys, params, message):
    from gaitstack.cli import main

    path = tmp_path / "m.toml"
    path.write_text(manifest(params))
    assert main(["validate", str(path)]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert message in err and "Traceback" not in err
