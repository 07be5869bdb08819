"""gaitstack-retarget: human gait clips onto gaitstack humanoids."""
