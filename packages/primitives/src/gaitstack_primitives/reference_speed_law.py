"""How a reference motion follows the commanded forward speed (ImitationParams), one definition for
the training environment (``locomotion_batch.py``) and the ``primitive`` controller that plays it.

For a command ``vx_d`` and the clip's speed ``v_ref``, a law with exponent ``e`` and bounds
``(lo, hi)`` gives the factor

    f = clip((max(vx_d, 0) / v_ref) ** e, lo, hi)       (1 when e = 0 or the clip does not move)

the cadence law's is the phase rate (cycles per clip cycle), the stride law's scales the chosen
joints' excursions about their cycle means:

    q_ref = q_mean + (1 + (f - 1) m) (q_clip - q_mean),   m (n,) 1 for a chosen joint, else 0
"""

from __future__ import annotations

import numpy as np


def speed_law(vx: np.ndarray | float, v_ref: float, exponent: float, bounds: tuple[float, float]) -> np.ndarray:
    """The factor ``f`` above for commands ``vx`` (any shape) [m/s]."""
    vx = np.asarray(vx, dtype=float)
    if exponent == 0.0 or v_ref < 0.05:
        return np.ones(vx.shape)
    return np.clip((np.maximum(vx, 0.0) / v_ref) ** exponent, *bounds)


def stride_mask(joint_names: list[str] | tuple[str, ...], chosen: list[str] | tuple[str, ...]) -> np.ndarray:
    """``m`` (n,): 1 for the joints named in ``chosen`` (a name or a name's ending), all when it is empty."""
    return np.array([not chosen or any(n == c or n.endswith(c) for c in chosen) for n in joint_names], dtype=float)


def scaled_reference(q: np.ndarray, q_mean: np.ndarray, stride: np.ndarray | float, mask: np.ndarray) -> np.ndarray:
    """``q_ref`` above for clip poses ``q`` (..., n) and stride factors broadcast against them
    (a number, or (B, 1) for a batch)."""
    return q_mean + (1.0 + (stride - 1.0) * mask) * (q - q_mean)
