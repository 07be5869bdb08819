"""The automaton-window score on scripted contact sequences."""

from __future__ import annotations

import numpy as np
from gaitstack.registry import get_registry
from gaitstack_primitives.contact_windows import automaton_windows

# feet order FR, FL, RR, RL (aliengo's robot.toml)
DIAG_A = [True, False, False, True]  # FR + RL down
DIAG_B = [False, True, True, False]  # FL + RR down
LEFT = [False, True, False, True]  # FL + RL (pace)
ALL = [True, True, True, True]


def machine(name):
    spec = get_registry().get("reward_machines", name)
    return spec.factory(spec.params())


def sequence(pattern: list[list[bool]], steps_each: int, total: int) -> np.ndarray:
    out = []
    while len(out) < total:
        for p in pattern:
            out += [p] * steps_each
    return np.array(out[:total])


def test_a_clean_trot_follows_the_trot_automaton_in_every_window():
    contacts = sequence([DIAG_A, DIAG_B], 12, 500)  # 50 Hz: 0.24 s per diagonal, 10 s
    r = automaton_windows(machine("trot"), contacts, 0.02)
    assert r["windows"] == 5 and r["follow_share"] == 1.0
    assert r["transitions_per_s"] > 3.5


def test_standing_a_pace_or_a_trot_that_stalls_do_not_follow_it():
    trot = machine("trot")
    assert automaton_windows(trot, sequence([ALL], 1, 500), 0.02)["follow_share"] == 0.0
    assert automaton_windows(trot, sequence([LEFT, [not c for c in LEFT]], 12, 500), 0.02)["follow_share"] == 0.0
    stalled = np.concatenate([sequence([DIAG_A, DIAG_B], 12, 250), sequence([ALL], 1, 250)])
    r = automaton_windows(trot, stalled, 0.02)
    assert 0.3 <= r["follow_share"] <= 0.6  # the windows of the second half fail


def test_four_beat_steps_between_diagonals_still_count():
    """Brief all-feet-down moments between the diagonal pairs (a slow trot) do not break it."""
    contacts = sequence([DIAG_A, ALL, DIAG_B, ALL], 6, 500)
    assert automaton_windows(machine("trot"), contacts, 0.02)["follow_share"] == 1.0
