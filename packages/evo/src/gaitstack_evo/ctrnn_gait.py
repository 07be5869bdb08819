"""``ctrnn-oscillator``: a CTRNN whose outputs set the parameters of per-leg sine oscillators.

Each leg group of the robot (robot.toml ``joint_groups``) has a *primary* joint (hip) and a
*secondary* joint (knee on ``quadruped-ctrnn``, ankle on ``biped``), and optionally a *coupled*
joint held at ``q_coupled = stand_coupled + coupling * (q_secondary - stand_secondary)`` (the
quadruped's ankle at -1/2 of the knee, so the toe stays vertical and the robot upright).

The 6 CTRNN outputs o in (0, 1) (see :mod:`gaitstack_evo.ctrnn`) are read every control tick as

    f   = f_min + (f_max - f_min) o_0                  oscillator frequency [Hz]
    A_p = A_primary_max o_1, A_s = A_secondary_max o_2 amplitudes [rad]
    psi = 2 pi o_3                                     secondary-after-primary phase lag [rad]
    s_a = 2 o_4, s_b = 2 o_5                           amplitude scale of the first / second half
                                                       of the legs (front/hind, left/right) [-]

and drive, for leg l with evolved phase shift phi_l and clock phase Phi (dPhi/dt = 2 pi f):

    q_primary,l   = stand + c_p + s_l A_p sin(Phi + phi_l)
    q_secondary,l = stand + c_s + s_l A_s sin(Phi + phi_l + psi)

with evolved oscillation offsets (c_p, c_s) [rad]. Closed loop (``sensors = true``): the network's
external inputs are ``I = W_in s`` with s = (foot contacts (n_legs,), roll, pitch [rad]).

Genotype, in this order (all genes bounded; initialised from N(0, 2^2), i.e. variance 4, clipped):

    weights   n*n   [-4, 4]     w_ji, row-major (from j to i)
    biases    n     [-16, 16]   theta
    tau       n     [-1, 1]     log-mapped to [tau_min, tau_max], tau_min >= control_dt
    offsets   2     [-1, 1]     times offset_scale [rad]: (c_p, c_s)
    phases    L     [-1, 1]     times pi [rad]: phi_l
    inputs    n*S   [-4, 4]     W_in (only with sensors): S = n_legs + 2
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from gaitstack import (
    ControlContext,
    Controller,
    GaitstackError,
    JointCommand,
    Params,
    RobotDescription,
    RobotState,
    VelocityCommand,
)
from pydantic import Field, model_validator

from gaitstack_evo.bounds import Bounds
from gaitstack_evo.ctrnn import CTRNN

N_NEURONS = 6


class CTRNNGaitParams(Params):
    genotype: list[float] = Field(
        default_factory=list, description="the evolved genes (layout in the module docstring); empty = all zero"
    )
    sensors: bool = Field(False, description="closed loop: foot contacts and roll/pitch feed the network")
    primary_joint: str = Field("hip", description="suffix of each leg's primary joint name (e.g. FL_hip)")
    secondary_joint: str = Field("knee", description="suffix of each leg's secondary joint name")
    coupled_joint: str = Field(
        "ankle", description="suffix of the joint held at a fixed relation to the secondary one; empty for none"
    )
    coupling: float = Field(-0.5, description="q_coupled - stand = coupling * (q_secondary - stand) [-]")
    f_min: float = Field(0.5, gt=0, description="lowest oscillator frequency [Hz]")
    f_max: float = Field(3.0, gt=0, description="highest oscillator frequency [Hz]")

    @model_validator(mode="after")
    def _frequency_range(self) -> CTRNNGaitParams:
        if self.f_max < self.f_min:  # checked at validation, before any run or evolution starts
            raise ValueError(f"f_max ({self.f_max} Hz) must not be below f_min ({self.f_min} Hz)")
        return self

    primary_amplitude: float = Field(0.6, ge=0, description="largest primary amplitude A_primary_max [rad]")
    secondary_amplitude: float = Field(0.6, ge=0, description="largest secondary amplitude A_secondary_max [rad]")
    offset_scale: float = Field(0.5, ge=0, description="oscillation offset per unit gene [rad]")
    tau_min: float = Field(0.02, gt=0, description="smallest time constant [s] (raised to control_dt if below)")
    tau_max: float = Field(1.0, gt=0, description="largest time constant [s]")
    kp: float | None = Field(None, gt=0, description="PD stiffness [N m/rad]; default robot.toml's")
    kd: float | None = Field(None, ge=0, description="PD damping [N m s/rad]; default robot.toml's")


@dataclass(frozen=True)
class GenotypeLayout:
    """Where each gene block lies in the flat genotype."""

    n: int
    legs: int
    sensors: int  # S, 0 for open loop

    @property
    def blocks(self) -> dict[str, tuple[int, int]]:
        sizes = {
            "weights": self.n * self.n,
            "biases": self.n,
            "tau": self.n,
            "offsets": 2,
            "phases": self.legs,
            "inputs": self.n * self.sensors,
        }
        out, start = {}, 0
        for name, size in sizes.items():
            out[name] = (start, start + size)
            start += size
        return out

    @property
    def size(self) -> int:
        return self.blocks["inputs"][1]

    def bounds(self) -> Bounds:
        limit = {"weights": 4.0, "biases": 16.0, "tau": 1.0, "offsets": 1.0, "phases": 1.0, "inputs": 4.0}
        upper = np.concatenate([np.full(b - a, limit[k]) for k, (a, b) in self.blocks.items()])
        return Bounds.of(-upper, upper)

    def split(self, genes: np.ndarray, where: str = "genotype") -> dict[str, np.ndarray]:
        genes = np.asarray(genes, dtype=float)
        if genes.shape != (self.size,):
            raise GaitstackError(
                f"genotype of length {genes.size}, expected {self.size} for {self.n} neurons, {self.legs} legs"
                f"{f' and {self.sensors} sensors' if self.sensors else ' (open loop)'}",
                where=where,
                fix="Evolve it with the same controller parameters (sensors, robot) that load it",
            )
        return {k: genes[a:b] for k, (a, b) in self.blocks.items()}


def layout_for(robot: RobotDescription, sensors: bool) -> GenotypeLayout:
    legs = len(robot.config.joint_groups)
    return GenotypeLayout(N_NEURONS, legs, legs + 2 if sensors else 0)


def initial_genotypes(layout: GenotypeLayout, count: int, rng: np.random.Generator) -> np.ndarray:
    """(count, size) genes from N(0, 4) (std 2), clipped to the bounds."""
    return layout.bounds().clip(rng.normal(0.0, 2.0, (count, layout.size)))


class CTRNNGait(Controller):
    def __init__(self, params: CTRNNGaitParams) -> None:
        self.p = params
        if params.f_max < params.f_min:
            raise GaitstackError(f"f_max {params.f_max} Hz < f_min {params.f_min} Hz", where="f_max")

    def _joint(self, robot: RobotDescription, group: str, suffix: str) -> int:
        names = robot.config.joint_groups[group]
        for name in names:
            if name.endswith(suffix):
                return robot.joint_names.index(name)
        raise GaitstackError(
            f"leg group '{group}' of robot '{robot.name}' has no joint ending in '{suffix}'",
            where="controller.params",
            choices=list(names),
            fix="Set primary_joint / secondary_joint / coupled_joint to suffixes of its joints",
        )

    def reset(self, context: ControlContext, state: RobotState) -> None:
        p, robot = self.p, context.robot
        self.layout = layout_for(robot, p.sensors)
        genes = np.asarray(p.genotype, dtype=float) if p.genotype else np.zeros(self.layout.size)
        g = self.layout.split(genes, where="controller.params.genotype")
        n, dt = self.layout.n, context.control_dt
        tau_min = max(p.tau_min, dt)
        tau = tau_min * (p.tau_max / tau_min) ** ((np.clip(g["tau"], -1.0, 1.0) + 1.0) / 2.0)
        self.net = CTRNN(g["weights"].reshape(n, n), g["biases"], tau, dt)
        self.w_in = g["inputs"].reshape(n, self.layout.sensors) if p.sensors else None
        self.offsets = g["offsets"] * p.offset_scale
        self.phases = g["phases"] * math.pi
        groups = list(robot.config.joint_groups)
        self.primary = np.array([self._joint(robot, grp, p.primary_joint) for grp in groups])
        self.secondary = np.array([self._joint(robot, grp, p.secondary_joint) for grp in groups])
        self.coupled = (
            np.array([self._joint(robot, grp, p.coupled_joint) for grp in groups]) if p.coupled_joint else None
        )
        half = len(groups) // 2
        self.half = np.array([0] * half + [1] * (len(groups) - half))  # first / second half of the legs
        self.stand = robot.pose("stand")
        self.q_target = self.stand.copy()
        nj = robot.n_joints
        self.kp = np.full(nj, p.kp) if p.kp is not None else robot.kp.copy()
        self.kd = np.full(nj, p.kd) if p.kd is not None else robot.kd.copy()
        self.dt = dt
        self.clock = 0.0
        self.last_outputs = self.net.outputs()

    def sensor_vector(self, state: RobotState) -> np.ndarray:
        roll, pitch, _ = state.rpy
        return np.concatenate([state.foot_contact.astype(float), [roll, pitch]])

    def compute(self, state: RobotState, command: VelocityCommand) -> JointCommand:
        p = self.p
        inputs = self.w_in @ self.sensor_vector(state) if self.w_in is not None else 0.0
        o = self.net.step(inputs)
        self.last_outputs = o
        self.clock += 2 * math.pi * (p.f_min + (p.f_max - p.f_min) * o[0]) * self.dt
        scale = 2.0 * np.where(self.half == 0, o[4], o[5])
        phase = self.clock + self.phases
        q = self.stand.copy()
        q[self.primary] += self.offsets[0] + scale * p.primary_amplitude * o[1] * np.sin(phase)
        q[self.secondary] += self.offsets[1] + scale * p.secondary_amplitude * o[2] * np.sin(phase + 2 * math.pi * o[3])
        if self.coupled is not None:
            q[self.coupled] = self.stand[self.coupled] + p.coupling * (q[self.secondary] - self.stand[self.secondary])
        self.q_target = q
        zeros = np.zeros_like(q)
        return JointCommand(q, zeros, self.kp, self.kd, zeros)

    def signals(self) -> dict:
        return {"ctrnn_outputs": self.last_outputs.copy()}
