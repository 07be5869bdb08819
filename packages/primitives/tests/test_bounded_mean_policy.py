"""The bounds loss on the policy's mean (ppo.mean_bound_coef, bounded_mean_policy.py)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from gaitstack_primitives.bounded_mean_policy import BoundedMeanPolicy, mean_bound_loss
from gaitstack_primitives.train_job import PPOParams
from pydantic import ValidationError
from stable_baselines3 import PPO


class _NoSignalEnv(gym.Env):
    """Reward 0 whatever the action: PPO's own loss gives a mean no direction, as at a clipped joint."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return self.observation_space.sample(), {}

    def step(self, action):
        return self.observation_space.sample(), 0.0, False, False, {}


def _ppo(coef: float) -> PPO:
    model = PPO(
        BoundedMeanPolicy,
        _NoSignalEnv(),
        n_steps=128,
        batch_size=64,
        n_epochs=10,
        learning_rate=1e-2,
        ent_coef=0.001,
        seed=0,
        device="cpu",
        policy_kwargs={"mean_bound_coef": coef, "mean_soft_bound": 1.1, "ent_coef": 0.001, "net_arch": [16]},
    )
    with torch.no_grad():
        model.policy.action_net.bias[:] = torch.tensor([5.0, -4.0])  # means far past the clip of [-1, 1]
    return model


def _means(model: PPO) -> np.ndarray:
    obs = torch.as_tensor(np.random.default_rng(1).uniform(-1, 1, (256, 3)), dtype=torch.float32)
    with torch.no_grad():
        return model.policy.get_distribution(obs).distribution.mean.numpy()


def test_mean_bound_loss_is_the_squared_excess_past_the_bound():
    mean = torch.tensor([[0.5, -1.0, 1.6], [3.1, -2.1, 0.0]])
    np.testing.assert_allclose(mean_bound_loss(mean, 1.1).numpy(), [0.25, 4.0 + 1.0], rtol=1e-6)


def test_the_bound_adds_its_gradient_and_leaves_the_logged_entropy_as_it_is():
    torch.manual_seed(0)
    bounded, plain = _ppo(0.5).policy, _ppo(0.0).policy
    plain.load_state_dict(bounded.state_dict())
    obs = torch.rand(32, 3) * 2 - 1
    actions = torch.rand(32, 2) * 2 - 1
    _, _, entropy_b = bounded.evaluate_actions(obs, actions)
    _, _, entropy_p = plain.evaluate_actions(obs, actions)
    torch.testing.assert_close(entropy_b, entropy_p)
    (-0.001 * entropy_b.mean()).backward()
    mean = plain.get_distribution(obs).distribution.mean
    (-0.001 * entropy_p.mean() + 0.5 * mean_bound_loss(mean, 1.1).mean()).backward()
    torch.testing.assert_close(bounded.action_net.bias.grad, plain.action_net.bias.grad)
    assert bounded.action_net.bias.grad.abs().min() > 0.1  # the bound's pull, not the entropy's ~0


def test_ppo_pulls_means_past_the_bound_back_only_with_the_bounds_loss():
    with_bound, without = _ppo(1.0), _ppo(0.0)
    with_bound.learn(2048)
    without.learn(2048)
    assert np.abs(_means(with_bound)).max() < 1.5
    assert np.abs(_means(without)).min() > 1.5  # a random walk, still past the clip everywhere


def test_the_bounds_loss_without_an_entropy_term_is_refused():
    with pytest.raises(ValidationError, match="ent_coef"):
        PPOParams(mean_bound_coef=0.1, ent_coef=0.0)
