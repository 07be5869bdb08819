"""Map loading cell for cell as ROS 1 map_server, and every kind of bad input."""

from __future__ import annotations

import numpy as np
import pytest
from gaitstack.errors import GaitstackError
from gaitstack_planner_rrt.occupancy_grid import OccupancyGrid
from gaitstack_planner_rrt.ros_map import load_map
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from .conftest import write_map

PIXELS = np.array([[0, 50, 100, 150, 200, 205, 230, 254, 255]], dtype=np.uint8)
# occ = (255 - p) / 255 with thresholds 0.65 / 0.196:
# p: 0 -> 1.0 occ; 50 -> 0.804 occ; 100 -> 0.608 mid; 150 -> 0.412 mid; 200 -> 0.216 mid;
# 205 -> 0.196078 mid (just above free_thresh); 230 -> 0.098 free; 254, 255 free
TRINARY = [100, 100, -1, -1, -1, -1, 0, 0, 0]
SCALE = [
    100,
    100,
    int(1 + 98 * (0.6078431 - 0.196) / (0.65 - 0.196)),
    int(1 + 98 * (0.4117647 - 0.196) / 0.454),
    int(1 + 98 * (0.2156863 - 0.196) / 0.454),
    int(1 + 98 * (0.1960784 - 0.196) / 0.454),
    0,
    0,
    0,
]


@pytest.mark.parametrize("mode,expected", [("trinary", TRINARY), ("scale", SCALE)])
def test_values_match_map_server(tmp_path, mode, expected):
    grid = load_map(write_map(tmp_path, PIXELS, mode=mode))
    assert grid.data[0].tolist() == expected


def test_raw_and_negate(tmp_path):
    raw = load_map(write_map(tmp_path, PIXELS, name="raw", mode="raw"))
    assert raw.data[0].tolist() == PIXELS[0].astype(np.int8).tolist()  # the byte, as int8
    neg = load_map(write_map(tmp_path, 255 - PIXELS, name="neg", negate=1))
    assert neg.data[0].tolist() == TRINARY


def test_row_zero_of_the_image_is_the_top(tmp_path):
    img = np.full((3, 4), 254, dtype=np.uint8)
    img[0, 1] = 0  # top row in the image
    grid = load_map(write_map(tmp_path, img, origin=(1.0, 2.0, 0.0), resolution=0.5))
    assert grid.data[2, 1] == 100 and grid.data[0, 1] == 0
    assert np.allclose(grid.cell_center(1, 2), [1.0 + 0.75, 2.0 + 1.25])  # largest y
    uv = grid.world_to_grid(np.array([[1.75, 3.25]]))
    assert np.allclose(uv, [[1.5, 2.5]])
    assert np.allclose(grid.grid_to_world(uv), [[1.75, 3.25]])


def test_transforms_round_trip_with_yaw():
    grid = OccupancyGrid(np.zeros((10, 10), dtype=np.int8), 0.1, (1.0, -2.0, 0.7))
    pts = np.random.default_rng(0).uniform(-3, 3, (50, 2))
    assert np.allclose(grid.grid_to_world(grid.world_to_grid(pts)), pts)


def test_real_turtlebot_map_counts(real_map):
    grid = load_map(real_map("turtlebot3_world"))
    assert grid.shape == (384, 384) and grid.resolution == 0.05 and grid.origin == (-10.0, -10.0, 0.0)
    from PIL import Image

    pixels = np.asarray(Image.open(real_map("turtlebot3_world").parent / "map.pgm"))
    assert (grid.data == 100).sum() == (pixels == 0).sum()
    assert (grid.data == 0).sum() == (pixels == 254).sum()
    assert (grid.data == -1).sum() == (pixels == 205).sum()
    assert (np.flipud(grid.data) == np.where(pixels == 0, 100, np.where(pixels == 254, 0, -1))).all()


def test_bad_inputs_are_clear_errors(tmp_path):
    with pytest.raises(GaitstackError, match="does not exist"):
        load_map(tmp_path / "none.yaml")
    yaml_path = write_map(tmp_path, PIXELS)
    (tmp_path / "gen.pgm").unlink()
    with pytest.raises(GaitstackError, match="map image 'gen.pgm' does not exist"):
        load_map(yaml_path)
    (tmp_path / "nokeys.yaml").write_text("image: gen.pgm\nresolution: 0.05\n")
    with pytest.raises(
        GaitstackError, match=r"lacks required keys \['origin', 'negate', 'occupied_thresh', 'free_thresh'\]"
    ):
        load_map(tmp_path / "nokeys.yaml")
    write_map(tmp_path, PIXELS, name="ok")
    for bad, pattern in (
        ("occupied_thresh: 1.5", "thresholds must lie in"),
        ("free_thresh: 0.9", "must be below"),
        ("mode: fancy", "unknown mode 'fancy'"),
        ("resolution: -1", "resolution must be positive"),
    ):
        key = bad.split(":")[0]
        text = "\n".join(line for line in (tmp_path / "ok.yaml").read_text().splitlines() if not line.startswith(key))
        (tmp_path / "bad.yaml").write_text(text + "\n" + bad + "\n")
        with pytest.raises(GaitstackError, match=pattern):
            load_map(tmp_path / "bad.yaml")
    (tmp_path / "garbage.yaml").write_text("image: [unclosed\n")
    with pytest.raises(GaitstackError, match="malformed YAML"):
        load_map(tmp_path / "garbage.yaml")


@pytest.mark.parametrize(
    "edit",
    [
        ("resolution: 0.05", "resolution: fine"),
        ("resolution: 0.05", "resolution: .nan"),
        ("resolution: 0.05", "resolution: .inf"),
        ("negate: 0", "negate: maybe"),
        ("origin: [0.0, 0.0, 0.0]", "origin: [x, 0.0, 0.0]"),
        ("origin: [0.0, 0.0, 0.0]", "origin: [.nan, 0.0, 0.0]"),
        ("occupied_thresh: 0.65", "occupied_thresh: [0.6]"),
        ("free_thresh: 0.196", "free_thresh: {a: 1}"),
    ],
)
def test_bad_map_yaml_values_are_named(tmp_path, edit):
    from gaitstack.errors import GaitstackError
    from gaitstack_planner_rrt.ros_map import load_map

    path = write_map(tmp_path, np.full((10, 10), 254))
    path.write_text(path.read_text().replace(*edit))
    key = edit[0].split(":")[0]
    with pytest.raises(GaitstackError, match=rf"{key}"):
        load_map(path)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_mutated_map_yaml_never_crashes(tmp_path, data):
    from gaitstack.errors import GaitstackError
    from gaitstack_planner_rrt.ros_map import load_map

    path = write_map(tmp_path, np.full((10, 10), 254))
    raw = bytearray(path.read_bytes())
    for _ in range(data.draw(st.integers(1, 5))):
        i = data.draw(st.integers(0, len(raw) - 1))
        if data.draw(st.booleans()):
            raw[i] = data.draw(st.integers(0, 255))
        else:
            del raw[i : i + data.draw(st.integers(1, 12))]
        if not raw:
            raw = bytearray(b"x")
    path.write_bytes(bytes(raw))
    try:
        grid = load_map(path)
    except GaitstackError:
        return
    assert grid.resolution > 0 and np.isfinite(grid.resolution)
