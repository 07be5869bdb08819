"""The corridor trial's fast path (open-loop chunks in MuJoCo's rollout, steered per chunk) against
the gaitstack run loop it replaces, and its vectorised clock reference against the gait's own."""

from __future__ import annotations

import numpy as np
import pytest
from gaitstack import ControlContext, RobotDescription, build_world
from gaitstack.sim.state_reader import StateReader
from gaitstack.world.flat import FlatGround, FlatParams
from gaitstack_evo.clock_gait import ClockGait, ClockGaitParams, ClockReference
from gaitstack_evo.rhex_trials import RhexTrialRunner, TrialParams
from gaitstack_robots import robot_folder


@pytest.fixture(scope="module")
def rhex():
    return RobotDescription.from_folder(robot_folder("rhex"))


def test_clock_reference_follows_the_gait_law_leg_by_leg(rhex):
    """The vectorised reference (ClockGait's and the fast path's) against the module docstring's law
    worked out one leg and one time at a time with clock_angle: tripod B half a cycle behind, the
    left stride shortened and the right lengthened by the turn command, no motion before start_time."""
    import math

    from gaitstack_evo.clock_gait import TRIPOD_B, clock_angle

    gait = ClockGaitParams(period=0.7, duty=0.45, sweep=1.1, offset=0.2, trim=0.1, start_time=0.3)
    reference = ClockReference(gait, rhex.joint_names)
    times = np.linspace(0.0, 3.0, 157)
    for yaw_rate in (0.0, 0.4, -1.3):
        theta, rate = reference.at(times, yaw_rate)
        for j, name in enumerate(rhex.joint_names):
            leg = name.split("_")[0]
            side = 1.0 if leg.startswith("L") else -1.0
            sweep = min(
                gait.sweep * min(max(1.0 - side * (gait.trim / 2 + gait.k_turn * yaw_rate), 0.2), 1.8),
                2 * math.pi - 0.1,
            )
            for k, t in enumerate(times):
                cycles = max(t - gait.start_time, 0.0) / gait.period + (0.5 if leg in TRIPOD_B else 0.0)
                th, r = clock_angle(np.array([cycles % 1.0]), gait.duty, sweep, gait.offset)
                assert theta[k, j] == pytest.approx(th[0] + 2 * math.pi * math.floor(cycles), abs=1e-12)
                assert rate[k, j] == pytest.approx(0.0 if t < gait.start_time else r[0] / gait.period, abs=1e-12)
    controller = ClockGait(gait)
    world = build_world(rhex, [("flat", FlatGround(FlatParams()))])
    controller.reset(ControlContext(rhex, world, 0.001, 0.002), StateReader(world).read(world.make_data()))
    assert np.array_equal(controller.reference(1.234, 0.4)[0], reference.at(np.array([1.234]), 0.4)[0][0])


@pytest.mark.slow
@pytest.mark.parametrize("steer_period, tolerance", [(0.002, 0.01), (0.05, 0.03)])
def test_fast_trial_agrees_with_the_run_loop(rhex, steer_period, tolerance):
    """Steered every tick the fast path is the loop's trial up to rounding (speed and specific
    resistance within 1 %); steered every 50 ms, within 3 %; an aborting gait aborts the same way."""
    gait = ClockGaitParams(period=0.6, sweep=1.0)
    loop = RhexTrialRunner(rhex, TrialParams(corridor_length=2.0))
    fast = RhexTrialRunner(rhex, TrialParams(corridor_length=2.0, fast_path=True, steer_period=steer_period))
    a, b = loop.run(gait), fast.run(gait)
    assert a.status == b.status == "done"
    assert b.speed == pytest.approx(a.speed, rel=tolerance)
    assert b.specific_resistance == pytest.approx(a.specific_resistance, rel=tolerance)
    turning = ClockGaitParams(period=0.8, sweep=0.8, trim=1.5)  # a hard turn leaves the corridor
    bad = fast.run(turning)
    assert bad.status == "failed" and set(bad.aborts) == set(loop.run(turning).aborts) == {"left the corridor"}
