"""Does a contact sequence follow a reward machine's automaton? Scored over fixed windows.

The machine (no dwell rule) is run over the foot contacts (T, f) at control rate. A window of
``window_s`` follows the automaton when, inside it, the machine completes at least one full cycle
(at least U transitions, U its number of states) and never stays in one state longer than
``max_stall_s`` (a robot standing in one pattern does not count). Returned: the share of windows
that follow it, and the mean number of machine transitions per second.
"""

from __future__ import annotations

import numpy as np


def automaton_windows(
    machine, contacts: np.ndarray, control_dt: float, window_s: float = 2.0, max_stall_s: float = 1.0, start: int = 0
) -> dict[str, float]:
    from gaitstack_reward_machines.reward_machine import VectorRewardMachine

    vrm = VectorRewardMachine(machine, 1, min_dwell=0)
    moved = np.zeros(len(contacts), bool)
    for k, c in enumerate(contacts):
        _, m = vrm.step(np.asarray(c, bool)[None, :])
        moved[k] = m[0]
    per = max(int(round(window_s / control_dt)), 1)
    stall = int(round(max_stall_s / control_dt))
    ok, total = 0, 0
    for a in range(start, len(contacts) - per + 1, per):
        w = moved[a : a + per]
        idx = np.flatnonzero(w)
        longest = int(np.max(np.diff(np.concatenate([[a], idx + a, [a + per]])))) if idx.size else per
        total += 1
        ok += int(idx.size >= len(machine.states) and longest <= stall)
    seconds = (len(contacts) - start) * control_dt
    return {
        "windows": total,
        "follow_share": ok / total if total else 0.0,
        "transitions_per_s": float(moved[start:].sum() / seconds) if seconds > 0 else 0.0,
    }
