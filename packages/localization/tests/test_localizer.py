"""The amcl localiser component: odometry drift, the scanner's mount, tracking and kidnap recovery."""

from __future__ import annotations

import math
import types

import gaitstack
import numpy as np
import pytest
from gaitstack_localization.amcl_localizer import AMCLLocalizer, AMCLLocalizerParams, base_frame_beams
from gaitstack_localization.grid_scan import grid_scan as cast
from gaitstack_localization.grid_scan import walled_room as room
from gaitstack_localization.odometry import Odometry, OdometryParams


def test_odometry_without_noise_is_the_true_motion_and_drift_grows_with_travel():
    exact = Odometry(
        OdometryParams(velocity_sigma=0, yaw_rate_sigma=0, scale_sigma=0, yaw_scale_sigma=0, yaw_bias_sigma=0)
    )
    exact.reset(np.array([1.0, 2.0, 0.5]), 0.0, np.random.default_rng(0))
    for k in range(1, 101):  # an arc
        t = k * 0.1
        pose = np.array([1.0 + math.sin(t), 2.0 + 1 - math.cos(t), 0.5 + t])
        got = exact.update(pose, t)
    assert np.allclose(got[:2], pose[:2], atol=1e-9)
    assert math.remainder(got[2] - pose[2], 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    # with a yaw-rate bias only: the heading drifts by bias * time
    biased = Odometry(OdometryParams(velocity_sigma=0, yaw_rate_sigma=0, scale_sigma=0, yaw_scale_sigma=0))
    biased.reset(np.zeros(3), 0.0, np.random.default_rng(3))
    for k in range(1, 51):
        got = biased.update(np.array([0.1 * k, 0.0, 0.0]), 0.1 * k)
    assert got[2] == pytest.approx(biased.yaw_bias * 5.0, rel=1e-6) and biased.yaw_bias != 0


def test_beams_are_moved_from_the_mount_into_the_base_frame():
    reading = {
        "ranges": np.array([1.0, np.inf]),
        "angles": np.array([0.0, 0.3]),
        "mount": np.array([0.2, 0.0, math.pi / 2]),  # 0.2 m ahead, looking left
    }
    ranges, angles = base_frame_beams(reading)
    assert ranges[0] == pytest.approx(math.hypot(0.2, 1.0)) and angles[0] == pytest.approx(math.atan2(1.0, 0.2))
    assert np.isinf(ranges[1])


def circle_pose(k):
    """Pose k of a walk round a circle of 2.5 m about the room's middle, 0.125 m a step."""
    phi = 0.05 * k
    return np.array([5.0 + 2.5 * math.cos(phi), 5.0 + 2.5 * math.sin(phi), phi + math.pi / 2])


def drive(localizer, occupied, res, first, steps, rng, dt=0.5):
    """Walk ``steps`` steps of the circle from step ``first``, scanning each; position errors per step."""
    angles = np.linspace(-math.radians(135), math.radians(135), 181)
    errors = []
    for k in range(first, first + steps):
        true = circle_pose(k)
        t = k * dt
        state = types.SimpleNamespace(t=t, base_pos=np.array([true[0], true[1], 0.3]), rpy=np.array([0, 0, true[2]]))
        scan = {
            "ranges": cast(occupied, res, true, angles) + rng.normal(0, 0.02, len(angles)),
            "angles": angles,
            "t": np.array(t),
            "range_max": np.array(10.0),
        }
        localizer.update(state, {"lidar": scan})
        errors.append(math.hypot(*(localizer.estimate()[:2] - true[:2])))
    return errors


def test_the_localizer_tracks_and_recovers_after_a_kidnap():
    occupied, free, res = room()
    grid = gaitstack.GridMap(occupied, free, res, (0.0, 0.0))
    true = circle_pose(0)
    params = AMCLLocalizerParams(
        max_particles=2000,
        min_particles=300,
        update_min_d=0.1,
        update_min_a=0.1,
        sigma_hit=0.1,
        recovery_alpha_slow=0.001,
        recovery_alpha_fast=0.1,
        kidnap={"t": 30.5, "offset": (2.5, 1.5, 1.0)},
    )
    context = types.SimpleNamespace(rng=lambda stream: np.random.default_rng(7))
    localizer = AMCLLocalizer(params)
    state = types.SimpleNamespace(t=0.0, base_pos=np.array([*true[:2], 0.3]), rpy=np.array([0, 0, true[2]]))
    localizer.reset(context, state, grid)
    rng = np.random.default_rng(2)
    before = drive(localizer, occupied, res, 1, 60, rng)
    assert np.median(before[20:]) < 0.15 and localizer.converged()
    after = drive(localizer, occupied, res, 61, 120, rng)
    assert max(after[:3]) > 1.0  # the kidnap threw the belief off ...
    assert np.median(after[-20:]) < 0.2  # ... and random injection found the robot again


def test_a_missing_scanner_is_named():
    occupied, free, res = room()
    localizer = AMCLLocalizer(AMCLLocalizerParams(sensor="laser"))
    state = types.SimpleNamespace(t=0.0, base_pos=np.array([3.0, 3.0, 0.3]), rpy=np.zeros(3))
    localizer.reset(None, state, gaitstack.GridMap(occupied, free, res, (0.0, 0.0)))
    state.t = 0.1
    with pytest.raises(gaitstack.GaitstackError, match="no reading from sensor 'laser'"):
        localizer.update(state, {"lidar": {}})


def test_returns_from_the_floor_of_a_pitched_scanner_are_dropped():
    from gaitstack_localization.amcl_localizer import drop_ground_returns

    h, pitch = 0.4, math.radians(2.0)  # nose down 2 deg: straight ahead meets the floor 11.5 m away
    state = types.SimpleNamespace(base_pos=np.array([0.0, 0.0, 0.3]), rpy=np.array([0.0, pitch, 0.0]))
    reading = {
        "ranges": np.array([5.0, 11.4, 11.4, 11.4]),
        "angles": np.array([0.0, 0.0, math.pi / 2, math.pi]),
        "mount_z": np.array(0.1),
    }
    kept = drop_ground_returns(reading, state, 0.1)
    assert h / math.sin(pitch) == pytest.approx(11.46, abs=0.01)
    assert kept[0] == 5.0  # a wall nearer than the floor stays
    assert np.isinf(kept[1])  # ahead, at the floor's distance: the floor
    assert kept[2] == 11.4 and kept[3] == 11.4  # sideways the beam stays level; behind it rises
