"""CTRNN integration against closed forms, the genotype layout and its errors."""

from __future__ import annotations

import numpy as np
import pytest
from gaitstack.errors import GaitstackError
from gaitstack.robot import RobotDescription
from gaitstack_evo.ctrnn import CTRNN, sigmoid
from gaitstack_evo.ctrnn_gait import GenotypeLayout, initial_genotypes, layout_for
from gaitstack_robots import robot_folder


def test_uncoupled_neuron_matches_the_closed_form():
    """W = 0, constant input I: Euler gives y_k = I + (y0 - I)(1 - dt/tau)^k exactly, and the
    continuous solution I + (y0 - I) exp(-t/tau) to O(dt)."""
    tau, dt, inputs = np.array([0.1, 0.5, 1.0]), 0.001, np.array([1.0, -2.0, 0.5])
    net = CTRNN(np.zeros((3, 3)), np.zeros(3), tau, dt)
    net.y = np.array([0.3, 0.0, -1.0])
    y0 = net.y.copy()
    for _ in range(500):
        net.step(inputs)
    k, t = 500, 0.5
    assert np.allclose(net.y, inputs + (y0 - inputs) * (1 - dt / tau) ** k, atol=1e-12)
    assert np.allclose(net.y, inputs + (y0 - inputs) * np.exp(-t / tau), atol=3e-3)


def test_coupled_fixed_point_and_weight_direction():
    """weights[j, i] is from j to i: neuron 1 is driven by neuron 0's output only, and settles at
    y1* = w01 sigma(y0* + theta0)."""
    w = np.zeros((2, 2))
    w[0, 1] = 3.0
    net = CTRNN(w, np.array([0.5, 0.0]), np.array([0.05, 0.05]), 0.01)
    for _ in range(2000):
        net.step(np.array([0.2, 0.0]))
    assert net.y[0] == pytest.approx(0.2, abs=1e-9)
    assert net.y[1] == pytest.approx(3.0 * sigmoid(np.array(0.7)), abs=1e-9)


def test_tau_below_dt_is_refused():
    with pytest.raises(GaitstackError, match="time constant"):
        CTRNN(np.zeros((2, 2)), np.zeros(2), np.array([0.005, 0.1]), dt=0.01)


def test_layout_sizes_bounds_and_wrong_length():
    quad = layout_for(RobotDescription.from_folder(robot_folder("quadruped-ctrnn")), sensors=False)
    closed = layout_for(RobotDescription.from_folder(robot_folder("quadruped-ctrnn")), sensors=True)
    biped = layout_for(RobotDescription.from_folder(robot_folder("biped")), sensors=False)
    assert quad.size == 36 + 6 + 6 + 2 + 4
    assert closed.size == quad.size + 6 * (4 + 2)
    assert biped.size == 36 + 6 + 6 + 2 + 2
    b = quad.bounds()
    blocks = quad.blocks
    assert np.all(b.upper[slice(*blocks["weights"])] == 4) and np.all(b.upper[slice(*blocks["biases"])] == 16)
    assert np.all(b.upper[slice(*blocks["offsets"])] == 1)
    genes = initial_genotypes(quad, 200, np.random.default_rng(0))
    assert np.all(genes >= b.lower) and np.all(genes <= b.upper)
    w = genes[:, slice(*blocks["weights"])]
    assert 1.6 < np.std(w[np.abs(w) < 4]) < 2.2  # N(0, 4): std 2 before clipping
    with pytest.raises(GaitstackError, match="genotype of length 10, expected 54"):
        quad.split(np.zeros(10))
    assert GenotypeLayout(6, 4, 0).size == quad.size


def test_frequency_range_is_checked_at_validation():
    import pytest
    from gaitstack_evo.ctrnn_gait import CTRNNGaitParams
    from pydantic import ValidationError

    with pytest.raises(ValidationError, match=r"f_max \(1.0 Hz\) must not be below f_min \(2.0 Hz\)"):
        CTRNNGaitParams(f_min=2.0, f_max=1.0)
