"""The SB3 callback of ``train-primitive``: progress bar, learning curve, TensorBoard reward terms,
periodic atomic checkpoints, periodic evaluations (``policy_evaluation``), and the optional bound on
the policy's action std."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback


class TrainingCallback(BaseCallback):
    def __init__(
        self,
        venv,
        out: Path,
        total: int,
        checkpoint_every: int,
        state: dict,
        save: Callable[[], None],
        progress: bool,
        title: str,
        max_action_std: float | None = None,
        evaluate: Callable[[], None] | None = None,
        evaluate_every: int | None = None,
        before_rollout: Callable[[int], None] | None = None,
    ) -> None:
        super().__init__()
        self.before_rollout = before_rollout  # told the sample count before each rollout (a reference curriculum)
        self.evaluate, self.eval_every = evaluate, evaluate_every
        self._next_eval: int | None = None
        self.venv, self.out, self.total, self.every = venv, out, total, checkpoint_every
        self.state, self.save = state, save
        self.title, self.show = title, progress
        self.bar = None
        self.max_log_std = None if max_action_std is None else float(np.log(max_action_std))
        self._next = None
        self._terms: dict[str, list[float]] = {}
        self._returns: list[float] = []
        self._lengths: list[int] = []

    def _on_training_start(self) -> None:
        self._next = (self.num_timesteps // self.every + 1) * self.every
        if self.eval_every:
            self._next_eval = (self.num_timesteps // self.eval_every + 1) * self.eval_every
        if self.show:
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeRemainingColumn,
            )

            self.bar = Progress(
                TextColumn("[bold]{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("{task.fields[status]}"),
                TimeRemainingColumn(),
            )
            self.bar.start()
            self.task = self.bar.add_task(self.title, total=self.total, completed=self.num_timesteps, status="")

    def _on_rollout_start(self) -> None:
        # here the previous rollout's update and its curve row are done: the state saved now resumes
        # exactly after them (saving mid-rollout would lose that rollout on resume); an evaluation due
        # now comes first, so the state saved holds its best
        if self.before_rollout is not None:
            self.before_rollout(self.num_timesteps)
        if self.evaluate is not None and self._next_eval is not None and self.num_timesteps >= self._next_eval:
            self._next_eval = (self.num_timesteps // self.eval_every + 1) * self.eval_every
            self.evaluate()
        if self.num_timesteps >= self._next:
            self._next = (self.num_timesteps // self.every + 1) * self.every
            self.save()
        if self.max_log_std is not None:
            import torch

            with torch.no_grad():
                self.model.policy.log_std.clamp_(max=self.max_log_std)

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", []):
            if "reward_terms" in info:
                for k, v in info["reward_terms"].items():
                    self._terms.setdefault(k, []).append(v)
                self._returns.append(info["episode"]["r"])
                self._lengths.append(info["episode"]["l"])
        return True

    def _on_rollout_end(self) -> None:
        v = self.venv
        row = {
            "timesteps": int(self.num_timesteps),
            "mean_step_reward": v.raw_reward_sum / max(v.raw_steps, 1),
            "ep_return": float(np.mean(self._returns)) if self._returns else float("nan"),
            "ep_length_s": float(np.mean(self._lengths)) * v.batch.control_dt if self._lengths else float("nan"),
            "fell_share": v.fell / max(v.episodes, 1) if v.episodes else float("nan"),
            "action_std": float(self.model.policy.log_std.detach().exp().mean()),
            "action_mean_outside": self._mean_outside(),
        }
        if getattr(self.model.policy, "mean_bound_coef", 0.0) > 0:  # the previous update's last minibatch
            row["mean_bound_loss"] = self.model.policy.last_mean_bound_loss
            self.logger.record("policy/mean_bound_loss", row["mean_bound_loss"])
        if v.batch.grid is not None:  # a terrain curriculum: the mean level reached
            row["terrain_level"] = float(v.batch.level.mean())
            self.logger.record("curriculum/terrain_level", row["terrain_level"])
        for k, total in v.stat_sums.items():  # the batch's rollout statistics: means per step and robot
            row[f"mean/{k}"] = total / max(v.raw_steps, 1)
            self.logger.record(f"rollout/{k}", row[f"mean/{k}"])
        v.stat_sums = {}
        for k, values in self._terms.items():
            row[f"term/{k}"] = float(np.mean(values))
            self.logger.record(f"reward/{k}", float(np.mean(values)))
        self.logger.record("episode/mean_step_reward_raw", row["mean_step_reward"])
        self.logger.record("policy/action_std_mean", row["action_std"])
        self.logger.record("policy/action_mean_outside", row["action_mean_outside"])
        if v.episodes:
            self.logger.record("episode/fell_share", row["fell_share"])
        self.state["curve"].append(row)
        v.raw_reward_sum, v.raw_steps, v.fell, v.episodes = 0.0, 0, 0, 0
        self._terms, self._returns, self._lengths = {}, [], []
        if self.bar is not None:
            self.bar.update(
                self.task, completed=self.num_timesteps, status=f"reward/step {row['mean_step_reward']:.2f}"
            )

    def _mean_outside(self) -> float:
        """Share of the rollout's (sample, joint) pairs whose Gaussian mean is past the action clip (|mu| > 1):
        those joints play the bound whatever the policy's gradient says (see bounded_mean_policy.py)."""
        import torch

        obs = self.model.rollout_buffer.observations
        with torch.no_grad():
            flat = torch.as_tensor(obs.reshape(-1, obs.shape[-1]), dtype=torch.float32)
            mean = self.model.policy.get_distribution(flat).distribution.mean
        return float((mean.abs() > 1.0).float().mean())

    def finish(self) -> None:
        if self.bar is not None:
            self.bar.stop()
            self.bar = None
