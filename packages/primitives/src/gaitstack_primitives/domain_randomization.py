"""Domain randomisation of the training environment: friction, added base mass, motor strength,
pushes, observation noise and action latency (legged_gym's set; every one off by default).

Per episode (drawn at reset, for each environment from the batch's seeded generator):

    friction     mu_e ~ U(friction_range): every geom's sliding friction set to mu_e (MuJoCo takes the
                 larger of a contact pair's coefficients, so terrain and feet agree)
    added mass   m_base += dm_e ~ U(added_mass_range) [kg] (inertia scaled with it)
    strength     the PD servo's stiffness and damping scaled by s_e ~ U(motor_strength_range)

These change the model, so a batch with any of them steps each environment on its own copy of the
compiled ``MjModel`` (a few MB each); without them all share one. Per step:

    pushes       every ``push_interval_s`` (each environment's own clock, from a random offset) the
                 base's horizontal velocity gets a kick of |dv| ~ U(0, push_velocity) in a random
                 direction [m/s] (impulse m |dv|: aliengo's 20 kg at 1 m/s is 20 N s)
    obs noise    uniform noise of +-(noise_scale x the block's level) on each observation block
                 (levels: joint position 0.01 rad, joint velocity 1.5 rad/s, angular velocity 0.2 rad/s,
                 gravity 0.05, linear velocity 0.1 m/s, quaternion 0.02, height 0.02 m; commands, actions,
                 machine state and phase exact)
    latency      the action acts ``action_delay`` control steps late (0 or more; a FIFO of actions)

The parameters are recorded in the training state and the primitive's train.toml (the env's
parameters) and in primitive.json (``training.randomization``).
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np
from gaitstack import Params
from pydantic import Field

NOISE_LEVELS = {
    "joint_pos": 0.01,
    "joint_vel": 1.5,
    "base_ang_vel": 0.2,
    "gravity": 0.05,
    "base_lin_vel": 0.1,
    "base_quat": 0.02,
    "base_height": 0.02,
}
"""Noise level of each observation block at noise_scale 1 (legged_gym's, plus the quaternion and
height, which its observation lacks)."""


class RandomizationParams(Params):
    friction_range: tuple[float, float] | None = Field(None, description="sliding friction per episode [-]")
    added_mass_range: tuple[float, float] | None = Field(None, description="mass added to the base per episode [kg]")
    motor_strength_range: tuple[float, float] | None = Field(
        None, description="scale of the PD stiffness and damping per episode [-]"
    )
    push_interval_s: float | None = Field(None, gt=0, description="time between pushes [s]; unset: no pushes")
    push_velocity: float = Field(1.0, ge=0, description="largest horizontal velocity kick of a push [m/s]")
    noise_scale: float = Field(0.0, ge=0, description="observation noise, in units of the block levels (0: none)")
    action_delay: int = Field(0, ge=0, le=5, description="control steps an action acts late")

    @property
    def changes_model(self) -> bool:
        return any(r is not None for r in (self.friction_range, self.added_mass_range, self.motor_strength_range))


class DomainRandomizer:
    """Applies :class:`RandomizationParams` to a batch's models, states, observations and actions."""

    def __init__(self, params: RandomizationParams, model: mujoco.MjModel, num_envs: int, obs_blocks: dict[str, int]):
        self.p = params
        self.base_model = model
        self.models = [copy.deepcopy(model) for _ in range(num_envs)] if params.changes_model else None
        self.step_models = self.models if self.models is not None else [model] * num_envs  # what each env steps
        self.push_clock = np.zeros(num_envs)
        self.friction = np.ones(num_envs)
        self.added_mass = np.zeros(num_envs)
        self.strength = np.ones(num_envs)
        self._delay: list[np.ndarray] = []
        levels = [np.full(size, NOISE_LEVELS.get(name, 0.0)) for name, size in obs_blocks.items()]
        self.noise_levels = np.concatenate(levels) * params.noise_scale if levels else np.zeros(0)

    def reset(self, index: np.ndarray, rng: np.random.Generator, base_body: int, actuators: np.ndarray) -> None:
        """New episode parameters for the environments ``index``."""
        p = self.p
        k = len(index)
        if p.push_interval_s is not None:
            self.push_clock[index] = rng.uniform(0.0, p.push_interval_s, k)
        if self.models is None:
            return
        if p.friction_range:
            self.friction[index] = rng.uniform(*p.friction_range, k)
        if p.added_mass_range:
            self.added_mass[index] = rng.uniform(*p.added_mass_range, k)
        if p.motor_strength_range:
            self.strength[index] = rng.uniform(*p.motor_strength_range, k)
        self._apply(index, base_body, actuators)

    def _apply(self, index: np.ndarray, base_body: int, actuators: np.ndarray) -> None:
        """Write the environments' episode parameters into their models."""
        p, base = self.p, self.base_model
        assert self.models is not None
        for i in index:
            m = self.models[i]
            if p.friction_range:
                m.geom_friction[:, 0] = self.friction[i]
            if p.added_mass_range:
                scale = (base.body_mass[base_body] + self.added_mass[i]) / base.body_mass[base_body]
                m.body_mass[base_body] = base.body_mass[base_body] * scale
                m.body_inertia[base_body] = base.body_inertia[base_body] * scale
            if p.motor_strength_range:
                s = self.strength[i]
                m.actuator_gainprm[actuators, 0] = base.actuator_gainprm[actuators, 0] * s
                m.actuator_biasprm[actuators, 1:3] = base.actuator_biasprm[actuators, 1:3] * s

    def push(
        self, datas: list[mujoco.MjData], base_dof: int, control_dt: float, rng: np.random.Generator
    ) -> np.ndarray:
        """Kick the environments whose push clock ran out; returns which were pushed (B,)."""
        p = self.p
        if p.push_interval_s is None:
            return np.zeros(len(datas), bool)
        self.push_clock -= control_dt
        due = self.push_clock <= 0
        for i in np.flatnonzero(due):
            angle, size = rng.uniform(0, 2 * np.pi), rng.uniform(0, p.push_velocity)
            datas[i].qvel[base_dof : base_dof + 2] += size * np.array([np.cos(angle), np.sin(angle)])
            self.push_clock[i] += p.push_interval_s
        return due

    def noisy(self, obs: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        if self.p.noise_scale == 0.0:
            return obs
        return obs + rng.uniform(-1.0, 1.0, obs.shape) * self.noise_levels

    def delayed(self, actions: np.ndarray) -> np.ndarray:
        """The actions to apply now: those of ``action_delay`` steps ago (zeros at an episode's start)."""
        d = self.p.action_delay
        if d == 0:
            return actions
        if not self._delay:
            self._delay = [np.zeros_like(actions) for _ in range(d)]
        self._delay.append(actions.copy())
        return self._delay.pop(0)

    def clear_delay(self, index: np.ndarray) -> None:
        for buffered in self._delay:
            buffered[index] = 0.0

    def get_state(self) -> dict[str, np.ndarray]:
        """The episode parameters, push clocks and delayed actions (exact resume); empty when off."""
        p = self.p
        if not (p.changes_model or p.push_interval_s is not None or p.action_delay):
            return {}
        out = {
            "rand/push_clock": self.push_clock.copy(),
            "rand/friction": self.friction.copy(),
            "rand/added_mass": self.added_mass.copy(),
            "rand/strength": self.strength.copy(),
        }
        if self._delay:
            out["rand/delay"] = np.stack(self._delay)
        return out

    def set_state(self, state: dict[str, np.ndarray], base_body: int, actuators: np.ndarray) -> None:
        if "rand/push_clock" not in state:
            return
        self.push_clock[...] = state["rand/push_clock"]
        self.friction[...], self.added_mass[...] = state["rand/friction"], state["rand/added_mass"]
        self.strength[...] = state["rand/strength"]
        if "rand/delay" in state:
            self._delay = list(np.array(state["rand/delay"]))
        if self.models is not None:
            self._apply(np.arange(len(self.push_clock)), base_body, actuators)
