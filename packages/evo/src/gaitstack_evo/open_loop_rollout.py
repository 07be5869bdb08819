"""Open-loop clock-gait rollouts through the core's fast path (``gaitstack.batch_rollout``, MuJoCo's
C rollout), many at once.

With no steering (zero yaw-rate command), the ``rhex-clock`` command depends only on time: the
reference, its low-pass filter and constant PD gains. So the whole control sequence of a trial is
tabulated up front (``gaitstack.open_loop_controls``) and every candidate is stepped in C, with no
Python per step; the PD servo law runs inside MuJoCo as in :func:`gaitstack.rollout`.

Shapes: ``controls`` (nbatch, nstep, nu); returned states (nbatch, nstep, nstate) in
``mjSTATE_FULLPHYSICS`` layout (time, qpos, qvel, act, ...).
"""

from __future__ import annotations

import numpy as np
from gaitstack import World, batch_rollout, open_loop_controls

from gaitstack_evo.clock_gait import ClockGait, ClockGaitParams


def clock_gait_controls(world: World, gait: ClockGaitParams, seconds: float, control_dt: float) -> np.ndarray:
    """The (nstep, nu) physics-rate control sequence of an unsteered clock gait; sets the model's PD
    gains (they are constant over a trial)."""
    return open_loop_controls(world, ClockGait(gait), seconds, control_dt)


def rollout_controls(world: World, controls: np.ndarray, threads: int = 1) -> np.ndarray:
    """Roll out (nbatch, nstep, nu) controls from the world's initial state; (nbatch, nstep, nstate)."""
    return batch_rollout(world, controls, threads)
