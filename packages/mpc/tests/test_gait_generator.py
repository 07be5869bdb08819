from __future__ import annotations

import numpy as np
import pytest
from gaitstack.errors import GaitstackError
from gaitstack_mpc.gait_generator import GaitGenerator, LegState
from gaitstack_mpc.gait_table import GaitTable, builtin_gait_files

FR, FL, RR, RL = range(4)


def table(name: str) -> GaitTable:
    return GaitTable.from_file(builtin_gait_files()[name])


def test_builtin_gaits_present():
    assert set(builtin_gait_files()) >= {"stand", "trot", "crawl", "bound", "pace", "gallop"}


def test_trot_pairs_diagonals_with_duty_factor():
    gen = GaitGenerator(table("trot"))
    sched = gen.contact_schedule(0.0, 0.001, 5000)  # 5 s at 1 ms
    assert (sched[:, FR] == sched[:, RL]).all() and (sched[:, FL] == sched[:, RR]).all()
    assert sched.mean(axis=0) == pytest.approx([0.6] * 4, abs=0.002)
    assert not (sched[:, FR] & ~sched[:, FL] == sched[:, FL] & ~sched[:, FR]).all()


@pytest.mark.parametrize(
    "name,pairs",
    [("bound", [(FR, FL), (RR, RL)]), ("pace", [(FR, RR), (FL, RL)])],
)
def test_pairs_move_together(name, pairs):
    sched = GaitGenerator(table(name)).contact_schedule(0.0, 0.001, 3000)
    for a, b in pairs:
        assert (sched[:, a] == sched[:, b]).all()


def test_crawl_keeps_three_feet_down():
    sched = GaitGenerator(table("crawl")).contact_schedule(0.0, 0.001, 3000)
    assert sched.sum(axis=1).min() >= 3


def test_phase_formula_matches_the_convention():
    t = GaitTable(
        name="x",
        stance_duration=[0.3] * 4,
        duty_factor=[0.6] * 4,
        init_phase_full_cycle=[0.9, 0, 0, 0.9],
        initial_leg_state=["swing", "stance", "stance", "swing"],
    )
    gen = GaitGenerator(t)
    # FR: cycle 0.5 s, starts at 0.9 of a swing-first cycle (ratio 0.4): stance, phase (0.9 - 0.4) / 0.6
    assert gen.desired_state[FR] == LegState.STANCE
    assert gen.phase[FR] == pytest.approx(0.5 / 0.6)
    gen.update(0.1, np.ones(4, dtype=bool))  # 0.1 s later: full phase 0.1 -> swing, phase 0.25
    assert gen.desired_state[FR] == LegState.SWING and gen.phase[FR] == pytest.approx(0.25)


def test_contact_detection_states():
    gen = GaitGenerator(table("trot"))
    t = 0.05 + 0.1  # FR in swing, past the detection threshold; FL in stance
    contacts = np.array([True, False, True, True])
    state = gen.update(t, contacts)
    assert gen.desired_state[FR] == LegState.SWING and state[FR] == LegState.EARLY_CONTACT
    assert gen.desired_state[FL] == LegState.STANCE and state[FL] == LegState.LOSE_CONTACT
    assert state[RR] == LegState.STANCE


def test_gait_switch_waits_for_the_end_of_the_cycle():
    gen = GaitGenerator(table("trot"))
    gen.request_gait(table("crawl"))
    times = np.arange(0.0, 1.2, 0.002)
    switched_at = None
    for t in times:
        gen.update(t, np.ones(4, dtype=bool))
        if gen.table.name == "crawl" and switched_at is None:
            switched_at = t
    # FR's trot cycle (0.5 s) starts at full phase 0.9: it wraps at t = 0.05 s
    assert switched_at == pytest.approx(0.05, abs=0.0021)
    assert gen.switches == 1


def test_bad_tables_are_clear_errors(tmp_path):
    with pytest.raises(ValueError, match="duty_factor"):
        GaitTable(
            name="x",
            stance_duration=[0.3] * 4,
            duty_factor=[1.5] * 4,
            init_phase_full_cycle=[0] * 4,
            initial_leg_state=["stance"] * 4,
        )
    with pytest.raises(ValueError, match="entries"):
        GaitTable(
            name="x",
            stance_duration=[0.3] * 4,
            duty_factor=[0.5] * 3,
            init_phase_full_cycle=[0] * 4,
            initial_leg_state=["stance"] * 4,
        )
    bad = tmp_path / "g.toml"
    bad.write_text("name = 'g'\nstance_duration = [0.3]\n")
    with pytest.raises(GaitstackError, match="invalid gait table"):
        GaitTable.from_file(bad)
