"""The core figures of metrics.json, computed from a recording."""

from __future__ import annotations

from typing import Any

import numpy as np

from gaitstack.sim.recorder import Recording
from gaitstack.types import VelocityCommand


def core_metrics(rec: Recording, mask: np.ndarray, fell: bool, wall_time_s: float) -> dict[str, Any]:
    """``fell``, ``duration_s``, ``distance_m`` (xy, start to end), per-component tracking errors
    ``mean_abs_error`` / ``max_abs_error`` over the ticks in ``mask`` (vx, vy in the heading frame
    [m/s]; yaw_rate about world z [rad/s]), and ``realtime_factor`` (simulated / wall time)."""
    n = rec.n
    duration = float(rec.t[-1] - rec.t[0]) if n > 1 else 0.0
    actual = np.stack([rec.heading_vel[:, 0], rec.heading_vel[:, 1], rec.yaw_rate], axis=-1) if n else np.zeros((0, 3))
    error = np.abs(rec.command - actual)[mask] if n else np.zeros((0, 3))
    mean_err = {c: (float(error[:, i].mean()) if len(error) else 0.0) for i, c in enumerate(VelocityCommand.COMPONENTS)}
    max_err = {c: (float(error[:, i].max()) if len(error) else 0.0) for i, c in enumerate(VelocityCommand.COMPONENTS)}
    distance = float(np.linalg.norm(rec.base_pos[-1, :2] - rec.base_pos[0, :2])) if n else 0.0
    return {
        "fell": bool(fell),
        "duration_s": duration,
        "distance_m": distance,
        "mean_abs_error": mean_err,
        "max_abs_error": max_err,
        "realtime_factor": float(duration / wall_time_s) if wall_time_s > 0 else float("inf"),
        "wall_time_s": float(wall_time_s),
        "ticks": int(n),
    }
