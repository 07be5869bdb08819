"""The vectorised form for stable-baselines3: a ``VecEnv`` over one :class:`LocomotionBatch`.

SB3's own ``DummyVecEnv`` would step B Gymnasium environments one by one in Python (observation,
reward table and machine per environment); here the batch computes all of those once, vectorised,
and only the ``mj_step`` call is per environment. Auto-reset as SB3 expects: a finished
environment is reset at once, its last observation goes to ``infos[i]["terminal_observation"]``
and ``infos[i]["TimeLimit.truncated"]`` marks truncation (so PPO bootstraps it).

Episode statistics (``infos[i]["episode"] = {"r", "l", "t"}``, as SB3's Monitor writes them) and
the per-term reward sums of each finished episode (``infos[i]["reward_terms"]``) feed the logger.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv

from gaitstack_primitives.env_params import LocomotionEnvParams
from gaitstack_primitives.locomotion_batch import LocomotionBatch


class LocomotionVecEnv(VecEnv):
    render_mode = None

    def __init__(
        self, params: LocomotionEnvParams, num_envs: int, seed: int = 0, batch: LocomotionBatch | None = None
    ) -> None:
        """A VecEnv over a new LocomotionBatch(params, num_envs, seed), or over ``batch`` (e.g. a subclass with
        another action: its params, size and seed are then the batch's)."""
        self.batch = batch if batch is not None else LocomotionBatch(params, num_envs, seed)
        num_envs = self.batch.num_envs
        d, m = self.batch.obs_spec.size, self.batch.action_dim
        super().__init__(
            num_envs, spaces.Box(-np.inf, np.inf, (d,), np.float32), spaces.Box(-1.0, 1.0, (m,), np.float32)
        )
        self._actions = np.zeros((num_envs, m))
        self._returns = np.zeros(num_envs)
        self._lengths = np.zeros(num_envs, dtype=np.int64)
        self._term_sums: dict[str, np.ndarray] = {}
        self._start = time.time()
        self.raw_reward_sum, self.raw_steps, self.fell, self.episodes = 0.0, 0, 0, 0  # read by the trainer
        self.stat_sums: dict[str, float] = {}  # sums of the batch's rollout statistics (info keys), read by the trainer

    def reset(self) -> np.ndarray:
        self._returns[:] = 0.0
        self._lengths[:] = 0
        self._term_sums = {}
        return self.batch.reset()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        obs, reward, terminated, truncated, info = self.batch.step(self._actions)
        self.last_info = info  # the batch's own (B,) arrays of this step, e.g. base_lin_vel for evaluations
        self._returns += reward
        self.raw_reward_sum += float(reward.sum())
        self.raw_steps += self.num_envs
        self.fell += int(terminated.sum())
        self.episodes += int((terminated | truncated).sum())
        for key in self.batch.rollout_stats:
            self.stat_sums[key] = self.stat_sums.get(key, 0.0) + float(np.sum(info[key]))
        self._lengths += 1
        for k, v in info["terms"].items():
            self._term_sums.setdefault(k, np.zeros(self.num_envs))
            self._term_sums[k] += v
        done = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if done.any():
            for i in np.flatnonzero(done):
                infos[i] = {
                    "terminal_observation": obs[i].copy(),
                    "TimeLimit.truncated": bool(truncated[i]),
                    "episode": {
                        "r": float(self._returns[i]),
                        "l": int(self._lengths[i]),
                        "t": round(time.time() - self._start, 6),
                    },
                    "reward_terms": {k: float(v[i]) for k, v in self._term_sums.items()},
                    "fell": bool(terminated[i]),
                }
                self._returns[i] = 0.0
                self._lengths[i] = 0
                for v in self._term_sums.values():
                    v[i] = 0.0
            obs = self.batch.reset(done)
        return obs, reward, done, infos

    def get_state(self) -> dict[str, np.ndarray]:
        """The batch's state plus this wrapper's running episode sums (exact resume)."""
        out = self.batch.get_state()
        out["vec/returns"], out["vec/lengths"] = self._returns.copy(), self._lengths.copy()
        for k, v in self._term_sums.items():
            out[f"vec/term/{k}"] = v.copy()
        return out

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        self.batch.set_state(state)
        self._returns[...], self._lengths[...] = state["vec/returns"], state["vec/lengths"]
        self._term_sums = {k[len("vec/term/") :]: np.array(v) for k, v in state.items() if k.startswith("vec/term/")}

    def close(self) -> None:
        pass

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [getattr(self, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *args, indices=None, **kwargs) -> list[Any]:
        return [getattr(self, method_name)(*args, **kwargs)]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False] * len(self._indices(indices))

    def _indices(self, indices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        return [indices] if isinstance(indices, int) else list(indices)

    def seed(self, seed: int | None = None):
        if seed is not None:
            self.batch.rng = np.random.default_rng(seed)
        return [seed] * self.num_envs
