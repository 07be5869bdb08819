"""gaitstack-mpc: convex MPC for quadrupeds with an open-loop gait generator."""
