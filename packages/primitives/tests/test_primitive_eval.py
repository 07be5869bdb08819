"""The evaluation's yaw-rate error over 1 s windows: a pelvis swing within each step cancels, a turn does not."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from gaitstack_primitives.primitive_eval import vx_error_over_windows, yaw_rate_error_over_windows


def _recording(turn: float, commanded: float, swing: float = 0.15, step_hz: float = 1.8, dt: float = 0.02):
    t = np.arange(0.0, 10.0, dt)
    yaw = turn * t + swing * np.sin(2 * np.pi * step_hz / 2 * t)  # one yaw swing per stride (two steps)
    rpy = np.zeros((len(t), 3))
    rpy[:, 2] = np.angle(np.exp(1j * yaw))  # wrapped, as the recording holds it
    command = np.zeros((len(t), 3))
    command[:, 2] = commanded
    return SimpleNamespace(n=len(t), rpy=rpy, command=command)


def test_the_swing_averages_out_and_a_turn_error_remains():
    # the stride's swing (0.15 rad at 0.9 Hz) alone: instantaneous rates up to 0.85 rad/s, over 1 s windows ~0
    still = yaw_rate_error_over_windows(_recording(0.0, 0.0, step_hz=2.0), 0.02, 0.0)
    assert still < 1e-6
    # turning at 0.2 rad/s when 0.3 is commanded: 0.1 rad/s (plus what the swing leaves over a window)
    assert yaw_rate_error_over_windows(_recording(0.2, 0.3, step_hz=2.0), 0.02, 0.0) == pytest.approx(0.1, abs=1e-6)
    # a stride that does not fit a window leaves part of the swing: bounded by 2 x swing / window
    assert yaw_rate_error_over_windows(_recording(0.0, 0.0, step_hz=1.8), 0.02, 0.0) <= 0.3


def test_the_speed_ripple_of_the_steps_averages_out_over_windows():
    dt = 0.02
    t = np.arange(0.0, 10.0, dt)
    vx = 0.6 + 0.15 * np.sin(2 * np.pi * 2.0 * t)  # two steps a second, +-0.15 m/s
    heading_vel = np.zeros((len(t), 3))
    heading_vel[:, 0] = vx
    command = np.zeros((len(t), 3))
    command[:, 0] = 0.75
    rec = SimpleNamespace(n=len(t), heading_vel=heading_vel, command=command)
    assert vx_error_over_windows(rec, dt, 0.0) == pytest.approx(0.15, abs=1e-6)  # 0.75 - 0.6: the mean is what is off
