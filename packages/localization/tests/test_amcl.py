"""amcl: each model against its formula, KLD bounds, resampling, and tracking in a simulated room."""

from __future__ import annotations

import math

import gaitstack
import numpy as np
import pytest
from gaitstack_localization.amcl import (
    AMCL,
    AMCLParams,
    LikelihoodField,
    kld_particle_count,
    likelihood_field_weights,
    low_variance_resample,
    sample_motion_odometry,
)
from gaitstack_localization.grid_scan import grid_scan
from gaitstack_localization.grid_scan import walled_room as room


def test_the_measurement_model_against_a_hand_computed_likelihood():
    occupied = np.zeros((5, 5), bool)
    occupied[2, 4] = True  # the cell centred at (4.5, 2.5) m
    field = LikelihoodField.from_occupancy(occupied, ~occupied, 1.0, (0.0, 0.0), max_dist=2.0)
    p = AMCLParams(sigma_hit=0.5, z_hit=0.8, z_rand=0.2)
    particle = np.array([[0.5, 2.5, 0.0]])
    # one beam straight ahead, 3.2 m: the end point (3.7, 2.5) lies in the cell centred (3.5, 2.5), 1 m from the obstacle
    w = likelihood_field_weights(particle, np.array([3.2]), np.array([0.0]), field, p, range_max=30.0)
    pz = 0.8 * math.exp(-(1.0**2) / (2 * 0.5**2)) + 0.2 / 30.0
    # the table is uint16: each beam's pz^3 within half a step, max pz^3 / 65535 / 2 (4e-6 here)
    step = (0.8 + 0.2 / 30.0) ** 3 / 65535
    assert w[0] == pytest.approx(1.0 + pz**3, abs=step / 2 + 1e-12)
    # a beam leaving the map reads the capped distance
    w_out = likelihood_field_weights(particle, np.array([20.0]), np.array([math.pi]), field, p, range_max=30.0)
    assert w_out[0] == pytest.approx(
        1.0 + (0.8 * math.exp(-(2.0**2) / (2 * 0.25)) + 0.2 / 30.0) ** 3, abs=step / 2 + 1e-12
    )


def test_the_motion_models_spread_follows_the_alphas():
    rng = np.random.default_rng(0)
    particles = np.zeros((20000, 3))
    moved = sample_motion_odometry(particles, np.zeros(3), np.array([1.0, 0.0, 0.0]), (0.1, 0.05, 0.2, 0.1), rng)
    assert moved[:, 0].mean() == pytest.approx(math.exp(-0.05 / 2), abs=0.01)  # E[t cos r1], r1 ~ N(0, alpha2)
    assert moved[:, 0].var() == pytest.approx(0.2, rel=0.1)  # alpha3 * trans^2
    assert moved[:, 1].var() == pytest.approx(0.05, rel=0.15)  # alpha2 * trans^2 of rot1, at 1 m
    assert moved[:, 2].var() == pytest.approx(0.1, rel=0.1)  # rot1 + rot2: 2 * alpha2 * trans^2


def test_kld_bounds():
    p = AMCLParams(min_particles=100, max_particles=5000)
    assert kld_particle_count(1, p) == 100
    counts = [kld_particle_count(k, p) for k in (2, 10, 50, 200, 5000)]
    assert counts == sorted(counts) and counts[-1] == 5000
    assert kld_particle_count(50, p) == pytest.approx(50 / (2 * 0.05) * 1.3, rel=0.3)


def test_low_variance_resampling_keeps_the_weights_distribution():
    weights = np.array([0.1, 0.2, 0.7])
    idx = low_variance_resample(weights, 10000, np.random.default_rng(0))
    assert np.allclose(np.bincount(idx, minlength=3) / 10000, weights, atol=1e-3)


def cast(occupied, resolution, pose, angles, range_max=10.0):
    return grid_scan(occupied, resolution, pose, angles, range_max)


@pytest.mark.parametrize("global_start", [False, True])
def test_the_filter_tracks_a_robot_in_a_room(global_start):
    occupied, free, res = room()
    field = LikelihoodField.from_occupancy(occupied, free, res, (0.0, 0.0), max_dist=2.0)
    true = np.array([3.0, 3.0, 0.3])
    params = AMCLParams(
        initial_pose=None if global_start else tuple(true + [0.2, -0.2, 0.1]),
        max_particles=3000 if global_start else 1000,
        min_particles=200,
        update_min_d=0.1,
        update_min_a=0.1,
        sigma_hit=0.1,
        seed=1,
    )
    amcl = AMCL(params)
    amcl.reset(field)
    rng = np.random.default_rng(2)
    angles = np.linspace(-math.radians(135), math.radians(135), 181)
    odom = true.copy()
    errors = []
    for step in range(60):  # a loop in the room
        turn = 0.15 if (step // 15) % 2 == 0 else -0.1
        delta = np.array([0.12 * math.cos(true[2]), 0.12 * math.sin(true[2]), turn])
        true = true + delta
        odom = odom + delta * (1 + rng.normal(0, 0.05, 3))  # odometry with drift
        ranges = cast(occupied, res, true, angles) + rng.normal(0, 0.02, len(angles))
        amcl.update(odom if step else odom, ranges, angles, 10.0)
        estimate = amcl.estimate()
        errors.append(math.hypot(*(estimate[:2] - true[:2])))
    assert np.median(errors[-20:]) < 0.15
    assert abs(math.remainder(estimate[2] - true[2], 2 * math.pi)) < 0.1


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"min_particles": 0}, "greater than or equal to 1"),
        ({"min_particles": 3000, "max_particles": 2000}, "min_particles (3000) must not exceed max_particles (2000)"),
        ({"sigma_hit": 0.0}, "greater than 0"),
    ],
)
def test_bad_parameters_are_refused(kwargs, message):
    with pytest.raises(Exception, match=message.replace("(", r"\(").replace(")", r"\)")):
        AMCLParams(**kwargs)


def test_update_before_reset_is_named():
    with pytest.raises(gaitstack.GaitstackError, match="reset\\(\\) the localiser with a map first"):
        AMCL().update(np.zeros(3), np.ones(3), np.zeros(3), 10.0)


def test_the_global_search_starts_most_particles_at_the_true_pose():
    """On the first scan the correlative search scores every grid pose of the free space; with the
    room's pillars the true pose stands out, so most particles start near it (a uniform start puts
    under 1 % within 0.5 m)."""
    occupied, free, res = room()
    field = LikelihoodField.from_occupancy(occupied, free, res, (0.0, 0.0), max_dist=2.0)
    true = np.array([3.1, 6.2, 0.7])
    angles = np.linspace(-math.radians(135), math.radians(135), 181)
    ranges = cast(occupied, res, true, angles) + np.random.default_rng(0).normal(0, 0.02, len(angles))
    spread = {}
    for search in (False, True):
        amcl = AMCL(AMCLParams(max_particles=3000, sigma_hit=0.1, global_search=search, global_search_step=0.25))
        amcl.reset(field)
        amcl.update(true, ranges, angles, 10.0)  # the first scan: no motion yet, the search runs
        near = np.hypot(*(amcl.particles[:, :2] - true[:2]).T) < 0.5
        heading = np.abs(np.remainder(amcl.particles[:, 2] - true[2] + math.pi, 2 * math.pi) - math.pi) < 0.2
        spread[search] = float((near & heading).mean())
    assert spread[False] < 0.01
    assert spread[True] > 0.5
