"""a1 trotting under convex-mpc navigates a generated mapped world (always runs: the map is made here)."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest
from gaitstack import api
from gaitstack.errors import GaitstackError

from .conftest import write_map


def room(tmp_path):
    """8 m x 5 m at 0.1 m/cell: outer walls and a 1.6 m x 2 m block in the middle."""
    img = np.full((50, 80), 254, dtype=np.uint8)
    img[[0, -1], :] = 0
    img[:, [0, -1]] = 0
    img[15:35, 32:48] = 0  # image rows 15..35 = y 1.5..3.5 m
    return write_map(tmp_path, img, name="room", resolution=0.1)


def manifest(map_path, start=(1.5, 2.5), goal=(6.5, 2.5), duration=40.0):
    return textwrap.dedent(f"""\
        name = "navigate-room"
        [robot]
        name = "a1"
        params = {{ base_position = [{start[0]}, {start[1]}] }}
        [world]
        terrain = [{{ name = "flat" }}, {{ name = "occupancy-map", params = {{ map = "{map_path}", wall_height = 0.4 }} }}]
        [controller]
        name = "convex-mpc"
        [task]
        name = "navigate"
        params = {{ map = "{map_path}", goal = [{goal[0]}, {goal[1]}], robot_radius = 0.35, duration = {duration} }}
        """)


@pytest.mark.slow
def test_a1_walks_round_the_block_to_the_goal(tmp_path):
    result = api.run(api.loads_manifest(manifest(room(tmp_path))), out=tmp_path / "run")
    m = result.metrics
    assert m["success"] and m["reached_goal"] and not m["touched_wall"] and not m["fell"], m
    assert m["final_distance_m"] <= 0.3
    assert m["min_clearance_walked_m"] > 0.3
    assert (tmp_path / "run" / "navigation.png").is_file()
    walked = result.recording.base_pos[:, :2]
    middle = (walked[:, 0] > 3.2) & (walked[:, 0] < 4.8)
    assert (np.abs(walked[middle, 1] - 2.5) > 1.0).all()  # it went round the block, not through it


def test_start_inside_an_obstacle_is_a_clear_error(tmp_path):
    stack = api.build(api.loads_manifest(manifest(room(tmp_path), start=(4.0, 2.5), duration=1.0)))
    with pytest.raises(GaitstackError, match="start .* inside an obstacle"):
        stack.run(write=False)


def test_unknown_planner_is_a_manifest_error(tmp_path):
    text = manifest(room(tmp_path)).replace("duration = 40.0 }", 'duration = 40.0, planner = { name = "rrt-conect" } }')
    with pytest.raises(GaitstackError, match="unknown planner 'rrt-conect'.*Did you mean 'rrt-connect'"):
        api.loads_manifest(text)


def test_blocked_follower_triggers_a_replan(tmp_path, monkeypatch):
    from gaitstack_planner_rrt.dwa import DWAStep

    stack = api.build(
        api.loads_manifest(
            manifest(room(tmp_path), duration=3.0).replace(
                "duration = 3.0 }", "duration = 3.0, replan_after = 3, stand_time = 0.0 }"
            )
        )
    )
    task = stack.task
    monkeypatch.setattr(task.follower, "step", lambda *a, **k: DWAStep(0.0, 0.0, True, np.zeros(2), None))
    m = stack.run(write=False).metrics
    assert m["replans"] >= 5 and not m["reached_goal"] and not m["success"]  # re-plans, never a bad success


def test_plan_cli_writes_path_and_picture(tmp_path, capsys):
    import json

    from gaitstack.cli import main

    code = main(
        [
            "plan",
            str(room(tmp_path)),
            "--start",
            "1.5,2.5",
            "--goal",
            "6.5,2.5",
            "--radius",
            "0.3",
            "--out",
            str(tmp_path / "plan"),
        ]
    )
    assert code == 0, capsys.readouterr().err
    record = json.loads((tmp_path / "plan" / "path.json").read_text())
    assert record["path"][0] == [1.5, 2.5] and np.allclose(record["path"][-1], [6.5, 2.5])
    assert (tmp_path / "plan" / "plan.png").is_file()
    assert (
        main(["plan", str(room(tmp_path)), "--start", "4.0,2.5", "--goal", "6.5,2.5", "--out", str(tmp_path / "x")])
        == 2
    )


def furnished_room(tmp_path):
    """The room with four 0.3 m pillars off the route (a bare rectangle with one block leaves the
    laser little to fix the position along the long walls by)."""
    img = np.full((50, 80), 254, dtype=np.uint8)
    img[[0, -1], :] = 0
    img[:, [0, -1]] = 0
    img[15:35, 32:48] = 0
    for x, y in ((0.8, 4.2), (2.5, 0.8), (5.5, 0.8), (7.2, 1.0)):  # image row = (5 - y) / 0.1
        r, c = int((5.0 - y) / 0.1), int(x / 0.1)
        img[r - 1 : r + 2, c - 1 : c + 2] = 0
    return write_map(tmp_path, img, name="furnished", resolution=0.1)


@pytest.mark.slow
def test_a1_reaches_the_goal_on_the_amcl_estimate(tmp_path):
    pytest.importorskip("gaitstack_localization", reason="the amcl localiser comes with gaitstack-localization")
    text = manifest(furnished_room(tmp_path)).replace(
        "duration = 40.0 }",
        'duration = 40.0, localizer = { name = "amcl", params = { sensor = "lidar", update_min_d = 0.1, '
        "alpha1 = 0.05, alpha2 = 0.05, alpha3 = 0.05, alpha4 = 0.05 } } }",  # odometry good to a few per cent
    )
    text += '[[sensors]]\nname = "lidar-2d"\nid = "lidar"\nparams = { rate_hz = 10.0, mount_position = [0.15, 0.0, 0.08] }\n'
    result = api.run(api.loads_manifest(text.replace("wall_height = 0.4", "wall_height = 0.6")), out=tmp_path / "run")
    m = result.metrics
    assert m["success"] and not m["touched_wall"], m
    loc = m["localization"]
    assert loc["filter_updates"] >= 10
    # from nav2's initial spread (0.5 m 1-sigma about the start) the filter settles within 3 m, then tracks
    assert loc["converged_after_m"] is not None and loc["converged_after_m"] <= 3.0, loc
    assert loc["tracking_position_error_median_m"] <= 0.10 and loc["tracking_yaw_error_median_rad"] <= 0.05, loc
    assert (tmp_path / "run" / "localization.png").is_file()


def test_a_rotated_map_is_refused_for_localisation():
    from gaitstack_planner_rrt.navigate_task import grid_map_of
    from gaitstack_planner_rrt.occupancy_grid import OccupancyGrid

    grid = OccupancyGrid(np.zeros((4, 4), np.int8), 0.1, (0.0, 0.0, 0.3), "rotated.yaml")
    with pytest.raises(GaitstackError, match="rotated .* axis-aligned"):
        grid_map_of(grid)
    flat = grid_map_of(OccupancyGrid(np.array([[0, 100], [-1, 0]], np.int8), 0.1, (1.0, 2.0, 0.0)))
    assert flat.occupied.tolist() == [[False, True], [False, False]]
    assert flat.free.tolist() == [[True, False], [False, True]] and flat.origin == (1.0, 2.0)
