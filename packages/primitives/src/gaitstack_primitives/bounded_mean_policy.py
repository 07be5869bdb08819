"""SB3's MLP actor-critic with a bounds loss on the Gaussian policy's mean (``ppo.mean_bound_coef``).

The environments clip actions to [-1, 1] while PPO scores the unclipped Gaussian. A mean past the bound then
changes nothing the robot does, so nothing in PPO's loss pulls it back: its gradient there is zero-mean noise
and the mean drifts. Measured (``tools/primitives/action_saturation.py``, 16 environments, 3 s, no pushes): the
humanoid22 walk v7's means lie past the bound for 52 % of joints and ticks (median |mu| 1.06, p99 6.4), the run's at
blend 0.75 for 67 % (median 1.84, p99 10.8), the aliengo plane trot's for 80 %; the deterministic policies are
bang-bang, and their saturated joints learn nothing. rl_games (the IsaacGymEnvs humanoid trainings) adds a bounds
loss for this; SB3's PPO has none, so this policy adds one::

    L_bound = c * mean_batch( sum_j relu(mu_j - b)^2 + relu(-b - mu_j)^2 )      mu (B, n_actions)

with c = ``mean_bound_coef`` and b = ``mean_soft_bound`` (a little past the clip, so a mean resting at the bound
keeps some of its samples inside). Written here because SB3's ``PPO.train`` sums a fixed loss,
``policy + ent_coef * (-mean(entropy)) + vf_coef * value``, with no hook for another term: the bound enters
through the entropy this policy returns to it, as a term that is zero in value (the logged entropy is the true
one) and whose gradient is that of ``L_bound / ent_coef``, so the total's gradient gains exactly ``grad L_bound``.
Hence ``ent_coef`` must be positive. The deterministic action is unchanged while the mean is past the bound
(the clip returns 1 for any mu >= 1): the loss moves means back in without a jolt in behaviour.
"""

from __future__ import annotations

from typing import Any

from stable_baselines3.common.policies import ActorCriticPolicy

from gaitstack_primitives.torch_setup import import_torch

torch = import_torch()


def mean_bound_loss(mean, bound: float):
    """(B,) per-sample ``sum_j relu(|mu_j| - bound)^2`` of the Gaussian means ``mean`` (B, n_actions)."""
    excess = torch.relu(mean - bound) + torch.relu(-bound - mean)
    return (excess * excess).sum(dim=-1)


class BoundedMeanPolicy(ActorCriticPolicy):
    """``MlpPolicy`` plus the bounds loss of the module docstring (the same modules and parameter names, so
    training states load into either)."""

    def __init__(self, *args: Any, mean_bound_coef: float, mean_soft_bound: float, ent_coef: float, **kwargs: Any):
        if mean_bound_coef > 0 and ent_coef <= 0:
            raise ValueError("the bounds loss enters through the entropy term: it needs ent_coef > 0")
        self.mean_bound_coef = float(mean_bound_coef)
        self.mean_soft_bound = float(mean_soft_bound)
        self._entropy_scale = self.mean_bound_coef / ent_coef if ent_coef > 0 else 0.0
        self.last_mean_bound_loss = 0.0  # the last minibatch's L_bound (read by the training callback)
        self._mean = None  # the Gaussian mean of the last distribution made (evaluate_actions reads it)
        super().__init__(*args, **kwargs)

    def _get_action_dist_from_latent(self, latent_pi):
        # SB3's evaluate_actions makes its distribution here: keeping its mean spares a second actor pass
        distribution = super()._get_action_dist_from_latent(latent_pi)
        self._mean = distribution.distribution.mean
        return distribution

    def evaluate_actions(self, obs, actions):
        values, log_prob, entropy = super().evaluate_actions(obs, actions)
        mean, self._mean = self._mean, None
        if self.mean_bound_coef <= 0 or entropy is None:
            return values, log_prob, entropy
        bound = mean_bound_loss(mean, self.mean_soft_bound)
        self.last_mean_bound_loss = float(self.mean_bound_coef * bound.mean().detach())
        # zero in value, grad(-ent_coef * mean(entropy)) gains + mean_bound_coef * grad(mean(bound))
        return values, log_prob, entropy - self._entropy_scale * (bound - bound.detach())
