"""``gaitstack/Locomotion-v0``: the Gymnasium form of :class:`~.locomotion_batch.LocomotionBatch`
(one environment).

    import gymnasium, gaitstack_primitives  # the import registers the id
    env = gymnasium.make("gaitstack/Locomotion-v0", robot="aliengo", reward_machine="trot")

Keyword arguments are the fields of :class:`~.env_params.LocomotionEnvParams`; a wrong one is a
clear error. Observation: Box (D,) float32 (layout in :mod:`.observation`); action: Box (n,) in
[-1, 1]. ``info`` carries each weighted reward term under ``reward/<term>``, the foot contacts and
the reward-machine state.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gaitstack import GaitstackError
from pydantic import ValidationError

from gaitstack_primitives.env_params import LocomotionEnvParams
from gaitstack_primitives.locomotion_batch import LocomotionBatch


def env_params(kwargs: dict[str, Any] | LocomotionEnvParams) -> LocomotionEnvParams:
    if isinstance(kwargs, LocomotionEnvParams):
        return kwargs
    try:
        return LocomotionEnvParams.model_validate(kwargs)
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(p) for p in err["loc"])
        raise GaitstackError(
            f"{err['msg']} (got {err.get('input')!r})",
            where=f"env.{where}",
            choices=list(LocomotionEnvParams.model_fields),
        ) from None


class LocomotionEnv(gym.Env):
    metadata = {"render_modes": []}

    def __init__(self, params: LocomotionEnvParams | None = None, **kwargs: Any) -> None:
        self.params = params or env_params(kwargs)
        self._seed = 0
        self.batch = LocomotionBatch(self.params, 1, seed=0)
        d = self.batch.obs_spec.size
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (d,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (self.batch.n,), np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self.batch.rng = np.random.default_rng(seed)
        obs = self.batch.reset()
        return obs[0], {}

    def step(self, action):
        obs, reward, terminated, truncated, info = self.batch.step(np.asarray(action)[None, :])
        out = {f"reward/{k}": float(v[0]) for k, v in info["terms"].items()}
        out["foot_contact"] = info["foot_contact"][0]
        if self.batch.vrm is not None:
            out["machine_state"] = int(self.batch.vrm.s.state[0])
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), out
