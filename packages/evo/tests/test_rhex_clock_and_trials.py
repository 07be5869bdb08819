from __future__ import annotations

import math

import numpy as np
import pytest
from gaitstack.errors import GaitstackError
from gaitstack_evo.clock_gait import GENES, ClockGaitParams, clock_angle
from gaitstack_evo.rhex_trials import Situation, TrialParams, TrialState, next_state


def test_clock_signal_knots_and_continuity():
    duty, sweep, offset = 0.4, 1.0, 0.2
    s = np.linspace(0, 1, 2001, endpoint=False)
    theta, rate = clock_angle(s, duty, sweep, offset)
    assert theta[0] == pytest.approx(offset - sweep / 2)  # first knot: stance starts
    before, _ = clock_angle(np.array([duty - 1e-12]), duty, sweep, offset)
    after, _ = clock_angle(np.array([duty]), duty, sweep, offset)
    assert before[0] == pytest.approx(offset + sweep / 2) and after[0] == pytest.approx(offset + sweep / 2)  # knot 2
    assert np.all(np.diff(theta) > 0)  # always forward, one full turn per cycle
    end, _ = clock_angle(np.array([1 - 1e-12]), duty, sweep, offset)
    assert end[0] - theta[0] == pytest.approx(2 * math.pi, abs=1e-6)
    assert rate[0] == pytest.approx(sweep / duty) and rate[-1] == pytest.approx((2 * math.pi - sweep) / (1 - duty))


def test_genotype_length_is_checked():
    assert ClockGaitParams.from_genotype(np.array([0.6, 0.5, 0.8, 0.0, 20.0, 0.5, 1.0, 0.0])).period == 0.6
    with pytest.raises(GaitstackError, match=f"genotype of length 3, expected {len(GENES)}"):
        ClockGaitParams.from_genotype(np.zeros(3))


P = TrialParams(corridor_length=8.0, runup=1.0, corridor_half_width=0.5, stall_time=3.0, stall_progress=0.05)


@pytest.mark.parametrize(
    "state,situation,expected,reason",
    [
        (TrialState.HOME, Situation(0, 0, 0, 0, 0), TrialState.RUNUP, None),
        (TrialState.RUNUP, Situation(0.5, 0.1, 0.1, 0.4, 1.0), TrialState.RUNUP, None),
        (TrialState.RUNUP, Situation(1.01, 0.1, 0.1, 0.4, 2.0), TrialState.EXPERIMENT, None),
        (TrialState.EXPERIMENT, Situation(5.0, 0.6, 0.1, 0.4, 5.0), TrialState.ABORT, "left the corridor"),
        (TrialState.EXPERIMENT, Situation(5.0, 0.0, 1.5, 0.4, 5.0), TrialState.ABORT, "flipped"),
        (TrialState.EXPERIMENT, Situation(5.0, 0.0, 0.1, 0.01, 4.0), TrialState.ABORT, "stalled"),
        (TrialState.EXPERIMENT, Situation(5.0, 0.0, 0.1, 0.01, 2.0), TrialState.EXPERIMENT, None),  # too early to call
        (TrialState.EXPERIMENT, Situation(9.0, 0.0, 0.1, 0.4, 20.0), TrialState.DONE, None),
    ],
)
def test_trial_state_machine(state, situation, expected, reason):
    assert next_state(state, situation, P) == (expected, reason)


@pytest.mark.slow
def test_hand_tuned_gait_completes_a_trial():
    from gaitstack.robot import RobotDescription
    from gaitstack_evo.rhex_trials import RhexTrialRunner
    from gaitstack_robots import robot_folder

    runner = RhexTrialRunner(RobotDescription.from_folder(robot_folder("rhex")), TrialParams(corridor_length=3.0))
    result = runner.run(ClockGaitParams(period=0.8, sweep=0.8))
    assert result.status == "done" and 0.2 < result.speed < 0.6
    assert 0 < result.specific_resistance < 5 and result.speed_weighted_resistance > result.specific_resistance
    bad = runner.run(ClockGaitParams(period=0.8, sweep=0.8, trim=1.5))  # a hard turn leaves the corridor
    assert bad.status == "failed" and bad.attempts == 3 and set(bad.aborts) == {"left the corridor"}
