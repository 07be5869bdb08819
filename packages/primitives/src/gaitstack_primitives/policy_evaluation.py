"""Evaluation during training, and the best policy kept by it.

Every ``every`` samples (after a PPO update) the current policy acts deterministically (the Gaussian's
mean) for one full episode in each of ``episodes`` held-out environments: their own seed, the same
initial states at every evaluation, the training normaliser's statistics frozen. Per evaluation:

    return      mean raw episode return (the reward the training maximises, unnormalised)
    fell_share  share of the episodes that ended in a fall or a forbidden contact
    length_s    mean episode length [s]
    vx_error    mean |v_x - v_x command| over every step [m/s]
    yaw_rate_error  mean |omega_z - yaw-rate command| over every step [rad/s] (the raw command, not the
                heading-held one)
    score       the selection metric: ``return`` (default) or ``survival`` (1 - fell_share, ties
                broken by the return)

The best score's policy weights and observation statistics are kept with the training state, and
the library primitive is exported from them, not from the last update: a run that drifts away from
its best (a bound whose action std grows, a humanoid that forgets) cannot take the best with it.
Deterministic actions draw no random numbers, so evaluations leave a resumed run bit-identical.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from gaitstack import Params
from pydantic import Field


class EvaluationParams(Params):
    every: int = Field(1_000_000, ge=1, description="samples between evaluations")
    episodes: int = Field(16, ge=1, le=256, description="held-out episodes per evaluation (one per environment)")
    seed: int = Field(100_000, ge=0, description="seed of the held-out environments (not the training's)")
    metric: Literal["return", "survival"] = Field("return", description="what selects the best policy")


def evaluate_policy(model, vecnorm, eval_env, seed: int, max_steps: int) -> dict[str, float]:
    """One deterministic episode in every environment of ``eval_env`` (a ``LocomotionVecEnv``, rewound
    with ``seed`` so every evaluation starts from the same states, commands and curriculum levels)
    with ``model`` acting on observations normalised by ``vecnorm``'s statistics (not updated); the
    module docstring's figures."""
    eval_env.batch.rewind(seed)
    obs = eval_env.reset()
    n = eval_env.num_envs
    returns, lengths = np.zeros(n), np.zeros(n, dtype=int)
    fell = np.zeros(n, dtype=bool)
    done = np.zeros(n, dtype=bool)
    vx_err, yaw_err, count = 0.0, 0.0, 0
    for _ in range(max_steps + 1):
        norm = vecnorm.normalize_obs(obs) if vecnorm.norm_obs else obs
        action, _ = model.predict(norm, deterministic=True)
        command = eval_env.batch.command[:, [0, 2]]  # (vx, yaw rate): a copy (fancy indexing)
        obs, reward, dones, infos = eval_env.step(action)
        live = ~done
        returns[live] += reward[live]
        lengths[live] += 1
        velocity = eval_env.last_info["base_lin_vel"][:, 0]
        vx_err += float(np.abs(velocity - command[:, 0])[live].sum())
        yaw_err += float(np.abs(eval_env.last_info["base_ang_vel"][:, 2] - command[:, 1])[live].sum())
        count += int(live.sum())
        for i in np.flatnonzero(dones & live):
            fell[i] = bool(infos[i].get("fell", False))
        done |= dones
        if done.all():
            break
    control_dt = eval_env.batch.control_dt
    return {
        "return": float(returns.mean()),
        "fell_share": float(fell.mean()),
        "length_s": float(lengths.mean() * control_dt),
        "vx_error": vx_err / max(count, 1),
        "yaw_rate_error": yaw_err / max(count, 1),
    }


def score(metrics: dict[str, float], metric: str) -> float:
    """The selection score of an evaluation (higher is better)."""
    if metric == "survival":
        return (1.0 - metrics["fell_share"]) * 1e6 + metrics["return"]
    return metrics["return"]


class BestPolicy:
    """The best evaluation so far and the weights and observation statistics that scored it."""

    def __init__(self) -> None:
        self.record: dict[str, Any] | None = None  # {"timesteps", "score", "metrics"}
        self.tensors: dict[str, Any] = {}  # policy state_dict copies
        self.obs_mean: np.ndarray | None = None
        self.obs_var: np.ndarray | None = None

    def offer(self, model, vecnorm, timesteps: int, value: float, metrics: dict[str, float]) -> bool:
        """Keep the current policy if ``value`` beats the best; returns whether it did."""
        if self.record is not None and value <= self.record["score"]:
            return False
        self.record = {"timesteps": int(timesteps), "score": float(value), "metrics": metrics}
        self.tensors = {k: v.detach().clone() for k, v in model.policy.state_dict().items()}
        self.obs_mean, self.obs_var = vecnorm.obs_rms.mean.copy(), vecnorm.obs_rms.var.copy()
        return True

    def apply(self, model, vecnorm) -> None:
        """Load the kept weights and statistics into ``model`` and ``vecnorm`` (for the export)."""
        model.policy.load_state_dict(self.tensors)
        vecnorm.obs_rms.mean, vecnorm.obs_rms.var = self.obs_mean.copy(), self.obs_var.copy()
