"""Continuous-time recurrent neural network (CTRNN), Euler-integrated.

    tau_i dy_i/dt = -y_i + sum_j w_ji sigma(y_j + theta_j) + I_i,     sigma(x) = 1 / (1 + exp(-x))

Shapes: n neurons; ``weights`` (n, n) with ``weights[j, i] = w_ji`` (from neuron j to neuron i),
``bias`` theta (n,), ``tau`` (n,) [s], inputs I (n,), state y (n,). One Euler step of size dt [s]:

    y <- y + dt / tau * (-y + W^T sigma(y + theta) + I)

which is stable only for dt <= tau (for dt > tau a single neuron overshoots its fixed point), so
``tau >= dt`` is enforced. Written by hand: six neurons, one matrix-vector product per tick; no
library adds anything here.
"""

from __future__ import annotations

import numpy as np
from gaitstack import GaitstackError


def sigmoid(x: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-x))


class CTRNN:
    def __init__(self, weights: np.ndarray, bias: np.ndarray, tau: np.ndarray, dt: float) -> None:
        self.weights = np.asarray(weights, dtype=float)
        self.bias = np.asarray(bias, dtype=float)
        self.tau = np.asarray(tau, dtype=float)
        n = self.bias.size
        if self.weights.shape != (n, n) or self.tau.shape != (n,):
            raise GaitstackError(
                f"CTRNN shapes: weights {self.weights.shape}, bias {self.bias.shape}, "
                f"tau {self.tau.shape}; expected ({n}, {n}), ({n},), ({n},)",
                where="ctrnn",
            )
        if dt <= 0 or np.any(self.tau < dt):
            raise GaitstackError(
                f"every time constant must be >= the Euler step dt = {dt} s, got tau = "
                f"{np.round(self.tau, 4).tolist()}",
                where="ctrnn.tau",
                fix="Raise tau_min or lower the control period",
            )
        self.dt = float(dt)
        self.y = np.zeros(n)

    @property
    def size(self) -> int:
        return self.bias.size

    def outputs(self) -> np.ndarray:
        """Firing rates sigma(y + theta) (n,) in (0, 1)."""
        return sigmoid(self.y + self.bias)

    def step(self, inputs: np.ndarray | float = 0.0) -> np.ndarray:
        """Advance one Euler step with external inputs I (n,) and return the new outputs."""
        dydt = (-self.y + self.weights.T @ self.outputs() + inputs) / self.tau
        self.y = self.y + self.dt * dydt
        return self.outputs()
