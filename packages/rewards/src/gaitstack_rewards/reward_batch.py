"""The quantities reward terms read, for a batch of B environments at one step.

Every field is an array with the batch first; a term reads only what it needs, and a missing field
is a clear error naming the term and the field. Frames: ``base_lin_vel`` and ``base_ang_vel`` in the
body (or heading) frame, ``foot_pos`` / ``foot_vel`` in world.

====================  ============  ==============================================
``command``           (B, 3)        (vx [m/s], vy [m/s], yaw rate [rad/s])
``base_lin_vel``      (B, 3)        [m/s]
``base_ang_vel``      (B, 3)        [rad/s]
``yaw_error``         (B,)          heading error to the commanded heading [rad]
``rpy``               (B, 3)        roll, pitch, yaw [rad]
``tau``               (B, n)        joint torques [N m]
``q`` / ``q_init``    (B, n)        joint positions, nominal positions [rad]
``qd``                (B, n)        joint velocities [rad/s]
``hip_index``         (h,)          columns of the hip (abduction) joints
``foot_contact``      (B, f)        bool
``foot_pos``          (B, f, 3)     [m]
``foot_vel``          (B, f, 3)     [m/s]
``action``            (B, n)        a_t; ``action_prev`` a_{t-1}; ``action_prev2`` a_{t-2}
``forbidden_contact`` (B,)          bool: a calf or the body touches anything
``q_ref``             (B, n)        reference joint positions at the same time as ``q`` (imitation) [rad]
``q_prev``            (B, n)        joint positions one control step earlier, ``q_ref_prev`` its reference
``contact_ref``       (B, f)        reference contact flags
``base_lin_vel_ref``  (B, 3)        reference base velocity [m/s]
====================  ============  ==============================================
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from gaitstack import GaitstackError


@dataclass
class RewardBatch:
    command: np.ndarray | None = None
    held_command: np.ndarray | None = None  # (B, 3) the command as the policy saw it (heading hold's yaw rate)
    base_lin_vel: np.ndarray | None = None
    base_ang_vel: np.ndarray | None = None
    yaw_error: np.ndarray | None = None
    rpy: np.ndarray | None = None
    tau: np.ndarray | None = None
    q: np.ndarray | None = None
    q_init: np.ndarray | None = None
    qd: np.ndarray | None = None
    hip_index: np.ndarray | None = None
    foot_contact: np.ndarray | None = None
    foot_pos: np.ndarray | None = None
    foot_vel: np.ndarray | None = None
    action: np.ndarray | None = None
    action_prev: np.ndarray | None = None
    action_prev2: np.ndarray | None = None
    forbidden_contact: np.ndarray | None = None
    q_ref: np.ndarray | None = None
    q_prev: np.ndarray | None = None
    q_ref_prev: np.ndarray | None = None
    contact_ref: np.ndarray | None = None
    base_lin_vel_ref: np.ndarray | None = None
    groups: dict[str, np.ndarray] | None = None  # joint-group name -> columns (imitation potentials)

    def need(self, name: str, term: str) -> Any:
        value = getattr(self, name)
        if value is None:
            have = [f.name for f in fields(self) if getattr(self, f.name) is not None]
            raise GaitstackError(
                f"reward term '{term}' needs '{name}', which the batch does not provide",
                where=f"reward term {term}",
                choices=have,
                fix="Fill it in the environment's batch",
            )
        return value

    @property
    def size(self) -> int:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.ndarray) and f.name != "hip_index" and value.ndim >= 1:
                return len(value)
        raise GaitstackError("empty reward batch", where="reward batch")

    def ones(self) -> np.ndarray:
        return np.ones(self.size)
