"""Fixed contact schedules of the two gaits the data factory plans: which foot stands when.

A foot with phase offset phi_i stands while ``frac(t / period + phi_i) < duty``. Feet in the a1 order
(FR, FL, RR, RL):

- ``trot``: the diagonal pairs alternate, FR + RL at offset 0.5, FL + RR at 0;
- ``bound``: the front pair, then the hind pair half a period later.

In the sagittal plane both feet of a pair stand at the same x, so a bound's stance alternates between
the front and the hind hips, and a trot's always has one front and one hind foot (two, with duty > 0.5).
"""

from __future__ import annotations

import numpy as np

FEET = ("FR", "FL", "RR", "RL")
GAIT_OFFSETS: dict[str, tuple[float, ...]] = {
    "trot": (0.5, 0.0, 0.0, 0.5),
    "bound": (0.0, 0.0, 0.5, 0.5),
}
GAITS = tuple(GAIT_OFFSETS)


def contact_schedule(gait: str, period: float, duty: float, times: np.ndarray, phase0: float = 0.0) -> np.ndarray:
    """(H, 4) bool: each foot's stance at times (H,) [s], the gait's clock started at ``phase0`` cycles."""
    if gait not in GAIT_OFFSETS:
        from gaitstack import GaitstackError

        raise GaitstackError(f"unknown gait '{gait}'", where="gait", choices=GAITS, got=gait)
    offsets = np.array(GAIT_OFFSETS[gait])
    return np.mod(times[:, None] / period + phase0 + offsets[None, :], 1.0) < duty


def stance_intervals(contact: np.ndarray) -> list[list[tuple[int, int]]]:
    """Per foot, its stance intervals [a, b) of steps (H, n) contact (an interval may start at 0 or end at H)."""
    out = []
    for column in contact.T:
        edges = np.flatnonzero(np.diff(np.concatenate([[0], column.astype(np.int8), [0]])))
        out.append([(int(a), int(b)) for a, b in zip(edges[0::2], edges[1::2], strict=True)])
    return out
