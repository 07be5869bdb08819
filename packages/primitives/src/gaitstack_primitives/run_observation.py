"""A trained policy's observation of one robot in the run loop, as the training batch builds it: one piece for
every controller that plays a policy of the locomotion batch (``primitive``, gaitstack-tvae's ``latent-policy``).

It keeps what the batch keeps between steps: the commanded heading of heading hold (it starts at the robot's
heading at reset and integrates the yaw-rate command from the second tick on, as the batch integrates it after
each step) and the two previous actions; it reads the terrain height under the base and the height scan from
the world (:mod:`.observation`).
"""

from __future__ import annotations

import numpy as np
from gaitstack import RobotState, VelocityCommand

from gaitstack_primitives.observation import (
    ObservationSpec,
    build_observation,
    height_scan,
    observed_command,
    scan_points_of,
)


class RunObservation:
    def __init__(
        self,
        meta: dict,
        spec: ObservationSpec,
        world,
        state: RobotState,
        control_dt: float,
        see_height_scan: bool = True,
    ) -> None:
        """``meta`` the policy's primitive.json, ``spec`` its observation; ``see_height_scan`` False fills the height
        scan's block with zeros (a student whose inputs leave those columns out)."""
        heading = meta.get("heading") or {}
        self.gain = float(heading.get("gain", 0.0))
        self.limit = float(heading.get("rate_limit", 1.0))
        self.spec, self.world, self.control_dt = spec, world, control_dt
        self.q_default = np.asarray(meta["action"]["q_default"])
        self.scan = scan_points_of(meta)
        self.see_height_scan = see_height_scan
        self.heading = float(state.rpy[2])
        self.first = True
        self.a1 = np.zeros((1, spec.action_size))
        self.a2 = np.zeros((1, spec.action_size))

    def command(self, state: RobotState, command: VelocityCommand) -> np.ndarray:
        """(1, 3) the command as the policy saw it in training (heading hold's correction in the yaw-rate slot)."""
        if not self.first:
            self.heading += command.yaw_rate * self.control_dt
        self.first = False
        return observed_command(
            np.array([[command.vx, command.vy, command.yaw_rate]]),
            np.array([self.heading - state.rpy[2]]),
            self.gain,
            self.limit,
        )

    def locomotion(self, state: RobotState, command: VelocityCommand, machine: np.ndarray | None = None) -> np.ndarray:
        """(1, D) the ``locomotion`` layout of the state (advances the commanded heading)."""
        cmd = self.command(state, command)
        x, y, z = state.base_pos
        height = np.array([z - self.world.ground_height(float(x), float(y))])
        scan = None
        if self.scan is not None:
            scan = (
                height_scan(self.world, state.base_pos[None], np.array([state.rpy[2]]), self.scan)
                if self.see_height_scan
                else np.zeros((1, len(self.scan)))
            )
        return build_observation(
            self.spec,
            state.q[None, :],
            self.q_default,
            state.qd[None, :],
            height,
            state.rotation[None],
            state.base_lin_vel[None],
            state.base_ang_vel[None],
            self.a1,
            self.a2,
            cmd,
            machine,
            height_scan=scan,
        )

    def act(self, action: np.ndarray) -> None:
        """Remember the action (m,) just taken (the next observations' previous actions)."""
        self.a2, self.a1 = self.a1, np.asarray(action, dtype=float).reshape(1, -1)
