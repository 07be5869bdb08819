"""The open-loop gait generator: a per-leg phase state machine driven by a gait table.

For leg i with cycle ``T_i = stance_i + swing_i`` and initial-state ratio
``r_i = duty_i`` (starts in stance) or ``1 - duty_i`` (starts in swing), at time ``t`` since the gait
began::

    phi_i  = ((t + init_phase_i T_i) mod T_i) / T_i           full-cycle phase in [0, 1)
    state  = initial_i          if phi_i < r_i,   phase = phi_i / r_i
           = other(initial_i)   otherwise,        phase = (phi_i - r_i) / (1 - r_i)

Contact detection (after ``contact_detection_phase_threshold`` of a phase): a planned swing with a
sensed contact is ``EARLY_CONTACT`` (treated as stance), a planned stance without contact is
``LOSE_CONTACT`` (treated as not bearing load).

Switching gaits (:meth:`request_gait`) takes effect at the end of the current cycle of the first
leg (when its full-cycle phase wraps), so no leg is cut off mid-swing by the new table; the new gait
then starts at its own phase 0.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np

from gaitstack_mpc.gait_table import GaitTable


class LegState(IntEnum):
    SWING = 0
    STANCE = 1
    EARLY_CONTACT = 2
    LOSE_CONTACT = 3


class GaitGenerator:
    def __init__(self, table: GaitTable, t0: float = 0.0) -> None:
        self._set_table(table, t0)
        self._pending: GaitTable | None = None
        self.leg_state = self.desired_state.copy()
        self.switches = 0

    def _set_table(self, table: GaitTable, t0: float) -> None:
        self.table = table
        self._t0 = t0
        self._cycle = table.cycle_duration  # (n,) [s]
        self._offset = np.asarray(table.init_phase_full_cycle) * self._cycle
        starts_stance = np.array([s == "stance" for s in table.initial_leg_state])
        self._initial = np.where(starts_stance, LegState.STANCE, LegState.SWING)
        duty = np.asarray(table.duty_factor)
        self._ratio = np.where(starts_stance, duty, 1 - duty)
        self._threshold = table.contact_detection_phase_threshold
        self._initial = self._initial.astype(int)
        self._other = np.where(starts_stance, int(LegState.SWING), int(LegState.STANCE))
        self._always_stance = duty >= 1.0
        self.desired_state, self.phase = self._desired(t0)
        self._last_full_phase = self._full_phase(t0)

    def _full_phase(self, t: float | np.ndarray) -> np.ndarray:
        """Full-cycle phase (n,) at time t, or (k, n) for times t (k, 1)."""
        return np.mod(t - self._t0 + self._offset, self._cycle) / self._cycle

    def _desired(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        phi = self._full_phase(t)
        first = phi < self._ratio
        state = np.where(first, self._initial, self._other)
        ratio = self._ratio
        phase = np.where(first, phi / np.maximum(ratio, 1e-12), (phi - ratio) / np.maximum(1 - ratio, 1e-12))
        state = np.where(self._always_stance, int(LegState.STANCE), state)
        phase = np.where(self._always_stance, phi, phase)
        return state, phase

    def request_gait(self, table: GaitTable) -> None:
        """Switch to ``table`` at the end of the current cycle."""
        if table.n_legs != self.table.n_legs:
            raise ValueError(f"gait '{table.name}' has {table.n_legs} legs, the current one {self.table.n_legs}")
        self._pending = table

    def update(self, t: float, contacts: np.ndarray) -> np.ndarray:
        """Advance to time ``t`` [s] with sensed ``contacts`` (n,) bool; returns ``leg_state`` (n,)."""
        full = self._full_phase(t)
        if self._pending is not None and full[0] < self._last_full_phase[0]:  # leg 0's cycle wrapped
            self._set_table(self._pending, t)
            self._pending = None
            self.switches += 1
            full = self._full_phase(t)
        self._last_full_phase = full
        self.desired_state, self.phase = self._desired(t)
        state = self.desired_state.copy()
        late = self.phase > self._threshold
        state[(self.desired_state == LegState.SWING) & contacts & late] = LegState.EARLY_CONTACT
        state[(self.desired_state == LegState.STANCE) & ~contacts & late] = LegState.LOSE_CONTACT
        self.leg_state = state
        return state

    def contact_schedule(self, t: float, dt: float, horizon: int) -> np.ndarray:
        """Planned stance (horizon, n) bool at ``t + k dt``, k = 0..horizon-1 (the table only)."""
        times = t + dt * np.arange(horizon)[:, None]  # (horizon, 1)
        return self._desired(times)[0] == LegState.STANCE

    @property
    def swing_duration(self) -> np.ndarray:
        return self.table.swing_duration

    @property
    def stance_duration(self) -> np.ndarray:
        return np.asarray(self.table.stance_duration)
