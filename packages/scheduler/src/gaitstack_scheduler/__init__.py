"""gaitstack-scheduler: perception-driven gait switching."""
