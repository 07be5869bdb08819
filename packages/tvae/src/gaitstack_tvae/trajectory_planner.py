"""Trot and bound trajectories of the sagittal body by successive QPs with footholds re-placed.

Each trajectory (``TrajectorySpec``: gait, speed, height, period, duty, clock phase, initial state) is
planned as:

1. the lever arms and footholds from the reference (CoM at ``x_0 + v t``, height h, no pitch);
2. solve the QP (``trajectory_qp``); re-place every stance's foothold at its hip's *neutral point*,
   where the hip is at mid-stance on the new CoM path (x + cos(theta) hip_x), and linearise the pitch
   about the new path and forces (``sagittal_srb.pitch_coupling``); repeat ``iterations`` times or until
   ``defect_estimate`` is below ``tol``; a trajectory still above it gets one more QP at OSQP tolerance
   ``REFINE_EPS`` (warm-started QPs stop at their tolerance, and the pitch integrates the residuals);
3. integrate the planned forces exactly (``sagittal_srb.rollout``): the stored states. The largest
   gap between the QP's states and these is the trajectory's *dynamics defect*.

Footholds fixed from the reference made the bound diverge; re-placing them at the neutral point after
each iterate is what made it converge (shared/notes/tvae.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitstack_tvae.contact_schedule import contact_schedule, stance_intervals
from gaitstack_tvae.sagittal_srb import SagittalBody, exact_step, pitch_coupling, rollout
from gaitstack_tvae.trajectory_qp import SagittalTrajectoryQP

REFINE_EPS = 1e-7
"""OSQP's tolerance of the one extra QP a trajectory gets when its defect estimate stays above ``tol``."""


@dataclass(frozen=True)
class TrajectorySpec:
    gait: str
    speed: float  # [m/s] commanded forward speed
    height: float  # [m] CoM height
    period: float  # [s] gait cycle
    duty: float  # stance share of a cycle per foot
    phase0: float  # [cycles] the gait clock at t = 0
    s0: np.ndarray  # (6,) initial state [x, z, theta, xdot, zdot, thetadot]


@dataclass(frozen=True)
class PlannedTrajectory:
    spec: TrajectorySpec
    states: np.ndarray  # (H + 1, 6) the exact rollout of the planned forces
    forces: np.ndarray  # (H, 2 n) [m g] per foot (u_x, u_z)
    footholds: np.ndarray  # (H, n) [m] x of each foot's stance foothold (where it stands at step k)
    contact: np.ndarray  # (H, n) bool
    defect: float  # [m or rad] max |QP state - exact rollout| over positions and pitch
    qp_iterations: int  # OSQP iterations, all successive QPs together
    successive: int  # successive QPs solved
    status: str  # OSQP's status of the last QP


def reference_states(spec: TrajectorySpec, horizon: int, dt: float) -> np.ndarray:
    """(H, 6) the references of s_1 .. s_H: x_0 + v t, the height, level, v forward."""
    t = dt * np.arange(1, horizon + 1)
    ref = np.zeros((horizon, 6))
    ref[:, 0] = spec.s0[0] + spec.speed * t
    ref[:, 1] = spec.height
    ref[:, 3] = spec.speed
    return ref


def neutral_footholds(
    body: SagittalBody, states: np.ndarray, contact: np.ndarray, spec: TrajectorySpec, dt: float
) -> np.ndarray:
    """(H, n) each stance's foothold: its hip's x at mid-stance on the CoM path states (H + 1, 6) (past
    the path's ends the hip moves on at the commanded speed; a stance cut by either end keeps its full
    length, duty x period)."""
    horizon = len(contact)
    out = np.zeros(contact.shape)
    stance_steps = spec.duty * spec.period / dt
    times = np.arange(horizon + 1)
    for i, intervals in enumerate(stance_intervals(contact)):
        hip = states[:, 0] + np.cos(states[:, 2]) * body.hip_x[i]  # (H + 1,)
        for a, b in intervals:
            if a == 0 and b < horizon:
                mid = b - stance_steps / 2
            elif b == horizon and a > 0:
                mid = a + stance_steps / 2
            else:
                mid = (a + b) / 2
            if mid < 0:
                x = hip[0] + spec.speed * mid * dt
            elif mid > horizon:
                x = hip[-1] + spec.speed * (mid - horizon) * dt
            else:
                x = float(np.interp(mid, times, hip))
            out[a:b, i] = x
        swing = ~contact[:, i]
        out[swing, i] = hip[:-1][swing]  # no force acts there: the hip's own x fills the lever arm
    return out


def defect_estimate(
    body: SagittalBody, states: np.ndarray, forces: np.ndarray, footholds: np.ndarray, dt: float
) -> float:
    """How far [m or rad] the exact rollout of ``forces`` will stray from the QP's ``states`` (H + 1, 6),
    without rolling out: each step's exact one-step error from the QP's own state, carried to the end
    through the error's (linear) dynamics, A + the pitch's coupling to the CoM at these forces
    (``pitch_coupling``; the pitch is sensitive: a lever-arm error of 0.25 mm at a trot's forces turns
    into 0.04 rad over a second)."""
    step = exact_step(body, states[:-1], forces, footholds, dt) - states[1:]  # (H, 6) one-step errors
    e, _ = pitch_coupling(body, states, forces, dt)
    horizon = len(forces)
    zero = np.zeros((1, 2))
    # x and z: a double integrator, blind to the pitch (errors e_j before step j, j = 0 .. H)
    vel = np.vstack([zero, np.cumsum(step[:, 3:5], axis=0)])
    pos = np.vstack([zero, np.cumsum(dt * vel[:-1] + step[:, 0:2], axis=0)])
    w = np.concatenate([pos[:-1], vel[:-1]], axis=1)  # (H, 4) [x, z, xdot, zdot] errors entering step k
    rate = np.concatenate([[0.0], np.cumsum((e[:, 1] * w).sum(axis=1) + step[:, 5])])
    pitch = np.concatenate([[0.0], np.cumsum(dt * rate[:-1] + (e[:, 0] * w).sum(axis=1) + step[:, 2])])
    assert len(pitch) == horizon + 1
    return float(max(np.abs(pos).max(), np.abs(pitch).max()))


def plan_trajectory(
    qp: SagittalTrajectoryQP,
    spec: TrajectorySpec,
    q_weights: np.ndarray,
    iterations: int = 4,
    tol: float = 1e-3,
    exact: bool = True,
) -> PlannedTrajectory:
    """The trajectory of ``spec`` on ``qp``'s body, horizon and step (module docstring). ``exact=False``
    returns the last QP's states and no defect (NaN), for callers that integrate many trajectories at
    once (``sagittal_srb.rollout`` takes a batch)."""
    body, horizon, dt = qp.body, qp.horizon, qp.dt
    times = dt * np.arange(horizon)
    contact = contact_schedule(spec.gait, spec.period, spec.duty, times, spec.phase0)
    s_ref = reference_states(spec, horizon, dt)
    path = np.vstack([spec.s0, s_ref])  # the planned CoM path (H + 1, 6)
    qp_iterations, solved = 0, 0
    solution = None
    footholds = neutral_footholds(body, path, contact, spec, dt)
    for it in range(iterations):
        planned = None if solution is None else solution.forces
        solution = qp.solve(spec.s0, s_ref, q_weights, contact, path, footholds, planned)
        qp_iterations += solution.iterations
        solved += 1
        path = solution.states
        estimate = defect_estimate(body, solution.states, solution.forces, footholds, dt)
        if estimate < tol or it == iterations - 1:
            break  # the footholds stay those of the last QP: its forces act there
        footholds = neutral_footholds(body, path, contact, spec, dt)
    assert solution is not None
    if estimate >= tol:  # converged but not accurate enough (a warm start stops OSQP at its tolerance)
        solution = qp.solve(spec.s0, s_ref, q_weights, contact, path, footholds, solution.forces, accuracy=REFINE_EPS)
        qp_iterations += solution.iterations
        solved += 1
    if not exact:
        return PlannedTrajectory(
            spec, solution.states, solution.forces, footholds, contact, np.nan, qp_iterations, solved, solution.status
        )
    states = rollout(body, spec.s0, solution.forces, footholds, dt)
    defect = float(np.abs(states[:, :3] - solution.states[:, :3]).max())
    return PlannedTrajectory(
        spec, states, solution.forces, footholds, contact, defect, qp_iterations, solved, solution.status
    )
