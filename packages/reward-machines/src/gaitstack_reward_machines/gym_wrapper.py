"""The product MDP as a Gymnasium wrapper: environment x reward machine.

The wrapped environment reports the machine's propositions (foot contacts, in the machine's
proposition order) in ``info[contact_key]`` after ``reset`` and every ``step``. The wrapper appends
the machine state (one-hot) and the dwell counter to the observation, adds the machine's reward to the
environment's, and reports ``info["rm_state"]`` and ``info["rm_reward"]``.
"""

from __future__ import annotations

from typing import Any, Literal

import gymnasium as gym
import numpy as np
from gaitstack import GaitstackError

from gaitstack_reward_machines.reward_machine import RewardMachine, VectorRewardMachine


class RewardMachineWrapper(gym.Wrapper):
    def __init__(
        self,
        env: gym.Env,
        machine: RewardMachine,
        *,
        contact_key: str = "foot_contact",
        min_dwell: int = 10,
        mode: Literal["bonus", "potential"] = "bonus",
        bonus: float = 400.0,
        gamma: float = 0.99,
        reward_scale: float = 1.0,
    ) -> None:
        super().__init__(env)
        space = env.observation_space
        if not isinstance(space, gym.spaces.Box) or len(space.shape) != 1:
            raise GaitstackError(
                "the reward-machine wrapper needs a flat Box observation space",
                where="RewardMachineWrapper",
                fix="Flatten the observation first",
            )
        extra = len(machine.states) + 1
        low = np.concatenate([space.low, np.zeros(extra)]).astype(space.dtype)
        high = np.concatenate([space.high, np.ones(extra)]).astype(space.dtype)
        self.observation_space = gym.spaces.Box(low, high, dtype=space.dtype)
        self.machine = machine
        self.rm = VectorRewardMachine(machine, 1, min_dwell=min_dwell, mode=mode, bonus=bonus, gamma=gamma)
        self.contact_key = contact_key
        self.reward_scale = reward_scale

    def _contacts(self, info: dict[str, Any]) -> np.ndarray:
        if self.contact_key not in info:
            raise GaitstackError(
                f"the environment's info lacks '{self.contact_key}'",
                where="RewardMachineWrapper",
                choices=list(info),
                fix="Report the foot contacts in info",
            )
        contacts = np.asarray(info[self.contact_key], dtype=bool).reshape(1, -1)
        if contacts.shape[1] != len(self.machine.propositions):
            raise GaitstackError(
                f"{contacts.shape[1]} contacts for {len(self.machine.propositions)} propositions",
                where="RewardMachineWrapper",
            )
        return contacts

    def _augment(self, obs: np.ndarray) -> np.ndarray:
        return np.concatenate([obs, self.rm.observation()[0]]).astype(self.observation_space.dtype)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.rm.reset()
        self._contacts(info)
        info = {**info, "rm_state": self.machine.states[self.rm.s.state[0]], "rm_reward": 0.0}
        return self._augment(obs), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        rm_reward, _ = self.rm.step(self._contacts(info))
        bonus = float(rm_reward[0]) * self.reward_scale
        info = {**info, "rm_state": self.machine.states[self.rm.s.state[0]], "rm_reward": bonus}
        return self._augment(obs), float(reward) + bonus, terminated, truncated, info
