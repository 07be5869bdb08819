"""gaitstack-primitives: learned gait primitives (PPO with reward tables and reward machines), the
``gaitstack/Locomotion-v0`` environment, the gait library and the ``primitive`` controller."""

from __future__ import annotations

import gymnasium as gym

ENV_ID = "gaitstack/Locomotion-v0"

if ENV_ID not in gym.registry:
    gym.register(id=ENV_ID, entry_point="gaitstack_primitives.locomotion_env:LocomotionEnv", disable_env_checker=False)
