"""gaitstack-rewards: reward terms, shaping, fitness functions and reward-health checks."""
