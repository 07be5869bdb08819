"""gaitstack-reward-machines: automata over contact propositions that teach a gait's contact pattern."""
