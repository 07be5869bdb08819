"""Simulation: reading the robot state, applying joint commands, recording, the run loop."""
