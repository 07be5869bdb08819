"""The latent-action environment: gaitstack-primitives' locomotion batch with the latent action.

Everything but the action is the locomotion batch's (terrain curriculum, commands, reward table,
terminations, randomisation, exact resume); the action (B, 16 + 12 + 1) becomes the actuators' targets
through :class:`~gaitstack_tvae.latent_action.LatentActionMap` (the frozen TVAE decoders and the torque
law ``tau = tau_dec + kp (q_pose - q + 0.2 a_aux) - kd qdot``), the PD gains are the law's (kp 80, kd 2 on
every joint, whatever the env's kp / kd say), the observation gains the gait, gait clock and gait-hold
blocks, and the reward the ``latent_kl`` term. ``info["gait"]`` is each robot's gait in force.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gaitstack_primitives.env_params import LocomotionEnvParams
from gaitstack_primitives.locomotion_batch import LocomotionBatch

from gaitstack_tvae.latent_action import LatentActionMap, LatentActionParams


class LatentActionBatch(LocomotionBatch):
    _STATE_ARRAYS = (*LocomotionBatch._STATE_ARRAYS, "gait_state", "z_state")
    rollout_stats = ("gait",)  # the learning curve's mean/gait: the share of steps in the bound

    def __init__(
        self, params: LocomotionEnvParams, latent: LatentActionParams, num_envs: int = 1, seed: int = 0
    ) -> None:
        from gaitstack import RobotDescription, get_registry

        robot = RobotDescription.from_folder(get_registry().get("robots", params.robot, where="env.robot").folder)
        self.latent_map = LatentActionMap(latent, robot, params.control_dt, num_envs)
        law = self.latent_map
        super().__init__(params.model_copy(update={"kp": law.kp, "kd": law.kd}), num_envs, seed)

    # the state arrays of the exact resume, as views of the map's
    @property
    def gait_state(self) -> np.ndarray:
        return self.latent_map.gait

    @property
    def z_state(self) -> np.ndarray:
        return self.latent_map.z

    def _action_size(self) -> int:
        return self.latent_map.size

    def _extra_observation_blocks(self) -> tuple[tuple[str, int], ...]:
        return LatentActionMap.EXTRA_BLOCKS

    def _actuator_targets(self, a: np.ndarray, base: np.ndarray) -> np.ndarray:
        return self.latent_map.targets(a, self.steps)

    def observe(self, rot: np.ndarray | None = None) -> np.ndarray:
        extra = self.latent_map.observation(self.steps)
        return np.concatenate([super().observe(rot), extra.astype(np.float32)], axis=1)

    def reset(self, mask: np.ndarray | None = None) -> np.ndarray:
        index = np.flatnonzero(np.ones(self.num_envs, bool) if mask is None else np.asarray(mask, bool))
        self.latent_map.reset(index)
        return super().reset(mask)

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        obs, reward, terminated, truncated, info = super().step(actions)
        kl = -self.latent_map.p.kl_weight * self.latent_map.kl()
        info["terms"]["latent_kl"] = kl
        info["gait"] = self.latent_map.gait.copy()
        info["tau_decoded"] = self.latent_map.tau_dec
        return obs, (reward + kl).astype(np.float32), terminated, truncated, info
