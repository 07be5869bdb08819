"""The corridor trial's fast path: the steered clock gait as open-loop chunks in MuJoCo's C rollout.

The gaitstack run loop (:func:`gaitstack.rollout`) spends tens of microseconds of Python on every
2 ms tick; a trial of 10-30 s simulated is thousands of ticks. Here the loop is cut into chunks of
``steer_period`` seconds. At each chunk's start the steering law reads the pose, once::

    yaw_rate = -k_y y - k_psi yaw                         (held over the chunk)

and the chunk's whole control sequence is tabulated with numpy (the clock reference at every tick
of the chunk, its low-pass filter as a first-order recursion, the PD servo's ctrl), then stepped by
``mujoco.rollout`` in C. The trial's state machine (:func:`gaitstack_evo.rhex_trials.next_state`)
and the energy integral run on the chunk's tick states as arrays, so that the Python cost is per
chunk, not per tick.

What differs from the loop: the steering command is held for ``steer_period`` (the loop updates it
every tick). The trial logic, the clock gait and the PD law are the same code or the same formulas
(the actuator force of the energy integral is recomputed from the rolled-out states, where the loop
reads MjData's); ``tests/test_steered_rollout.py`` compares the two on the same gaits.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from gaitstack import JointCommand, PDServo, World, steps_per_tick
from mujoco import rollout as mj_rollout

from gaitstack_evo.clock_gait import ClockGaitParams, ClockReference
from gaitstack_evo.rhex_trials import Situation, TrialParams, TrialState, next_state

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


class SteeredChunkTrial:
    """One corridor attempt of the clock gait on ``world`` (physics step ``world.model.opt.timestep``)
    at ``control_dt``, steered every ``params.steer_period`` seconds; :meth:`run` returns what
    :class:`~gaitstack_evo.rhex_trials.CorridorTrial` would: (v_av [m/s], P_av [W]) or an abort reason."""

    def __init__(self, world: World, params: TrialParams, control_dt: float) -> None:
        self.world, self.p, self.control_dt = world, params, control_dt
        model = world.model
        self.nsub = steps_per_tick(float(model.opt.timestep), control_dt)
        self.ticks_per_chunk = max(int(round(params.steer_period / control_dt)), 1)
        idx = world.indices
        self._act = np.asarray(idx.actuators)
        self._q_col = 1 + np.asarray(idx.joint_qpos)  # columns of mjSTATE_FULLPHYSICS: (time, qpos, qvel, ...)
        self._qd_col = 1 + model.nq + np.asarray(idx.joint_dof)
        self._base = 1 + idx.base_qpos  # x, y, z, qw, qx, qy, qz
        self._data = mujoco.MjData(model)
        self._nstate = mujoco.mj_stateSize(model, STATE_SPEC)
        limited = model.actuator_forcelimited[self._act].astype(bool)
        lo, hi = model.actuator_forcerange[self._act].T
        self._force_lo = np.where(limited, lo, -np.inf)
        self._force_hi = np.where(limited, hi, np.inf)

    def run(self, gait: ClockGaitParams, heading: float) -> tuple[float, float] | str:
        world, p, dt, nsub = self.world, self.p, self.control_dt, self.nsub
        model = world.model
        data = world.make_data()
        adr = world.indices.base_qpos
        data.qpos[adr + 3 : adr + 7] = [math.cos(heading / 2), 0.0, 0.0, math.sin(heading / 2)]
        mujoco.mj_forward(model, data)
        n = len(self._act)
        kp, kd = np.full(n, gait.kp), np.full(n, gait.kd)
        # the PD servo's gains into the model, as the loop's first command does (constant over a trial)
        PDServo(world).apply(mujoco.MjData(model), JointCommand(np.zeros(n), np.zeros(n), kp, kd, np.zeros(n)))
        gain = np.where(kp > 0, kp, 1.0)
        bias_q, bias_qd = model.actuator_biasprm[self._act, 1], model.actuator_biasprm[self._act, 2]
        reference = ClockReference(gait, world.robot.joint_names)
        start = np.empty(self._nstate)
        mujoco.mj_getState(model, data, start, STATE_SPEC)
        t0 = float(data.time)
        warmstart = data.qacc_warmstart.copy()
        filtered = data.qpos[world.indices.joint_qpos].copy()  # the gait's filter starts at the start pose
        alpha = gait.smoothing
        max_ticks = int(math.ceil((2 * p.max_time + 2 * p.stall_time) / dt))
        window = int(math.floor(p.stall_time / dt + 1e-9))  # ticks in the stall window
        xs = np.empty(max_ticks + 1)  # progress of every tick so far (the stall window looks back)
        x_origin = float(start[self._base])
        trial = next_state(TrialState.HOME, Situation(0, 0, 0, 0, 0), p)[0]
        entered, energy, t_exp, x_exp = t0, 0.0, 0.0, 0.0
        k0, m = 0, self.ticks_per_chunk
        while k0 < max_ticks:
            m = min(self.ticks_per_chunk, max_ticks - k0)
            # steering from the chunk's first state, held over the chunk
            qw, qx, qy, qz = start[self._base + 3 : self._base + 7]
            yaw = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
            yaw_rate = -p.k_y * start[self._base + 1] - p.k_psi * yaw
            times = dt * (k0 + np.arange(m))  # the gait's clock: time since the trial's start [s]
            theta, rate = reference.at(times, yaw_rate)
            q_ref = np.empty((m, n))
            for j in range(m):  # the filter's recursion: m steps of 6 values, cheap beside the physics
                filtered = filtered + alpha * (theta[j] - filtered)
                q_ref[j] = filtered
            ctrl = (kp * q_ref + kd * rate + 0.0) / gain  # (m, n): CommandApplier's law
            controls = np.zeros((m * nsub, model.nu))
            controls[:, self._act] = np.repeat(ctrl, nsub, axis=0)
            states, _ = mj_rollout.rollout(
                model, self._data, start[None], controls[None], initial_warmstart=warmstart[None]
            )
            states = states[0]  # (m nsub, nstate)
            warmstart = self._data.qacc_warmstart.copy()  # the solver's warm start carries across chunks
            ends = states[nsub - 1 :: nsub]  # (m, nstate): each tick's end state
            tick_starts = np.vstack([start[None], ends[:-1]])  # (m, nstate): what each tick reads
            # the state machine on the chunk's ticks
            x = tick_starts[:, self._base] - x_origin
            y = tick_starts[:, self._base + 1]
            qx, qy = tick_starts[:, self._base + 4], tick_starts[:, self._base + 5]
            tilt = np.arccos(np.clip(1 - 2 * (qx * qx + qy * qy), -1.0, 1.0))
            t = tick_starts[:, 0]
            xs[k0 : k0 + m] = x
            ks = k0 + np.arange(m)
            progress = x - xs[np.maximum(ks - window, 0)]
            # |tau . qdot| * dt of each tick as the loop reads it after the tick: MjData's actuator force,
            # which the last physics step computed from the state before it (the PD law, clipped as
            # MuJoCo clips it), times the joint rates after it
            last = states[nsub - 2 :: nsub] if nsub > 1 else tick_starts  # (m, nstate)
            force = gain * ctrl + bias_q * last[:, self._q_col] + bias_qd * last[:, self._qd_col]
            force = np.clip(force, self._force_lo, self._force_hi)
            power = np.abs(force * ends[:, self._qd_col]).sum(axis=1) * dt  # (m,) [J] per tick
            j = 0
            while j < m:
                event = self._first_event(trial, x[j:], y[j:], tilt[j:], progress[j:], t[j:] - entered)
                stop = m if event is None else j + event
                if trial is TrialState.EXPERIMENT:
                    energy += float(power[j:stop].sum())
                if event is None:
                    break
                i = stop
                new, reason = next_state(trial, Situation(x[i], y[i], tilt[i], progress[i], t[i] - entered), p)
                if new is TrialState.ABORT:
                    return reason or "aborted"
                entered = float(t[i])
                if new is TrialState.EXPERIMENT:
                    energy, t_exp, x_exp = 0.0, float(t[i]), float(x[i])
                if new is TrialState.DONE:
                    duration = float(t[i]) - t_exp
                    return (float(x[i]) - x_exp) / duration, energy / duration
                trial = new
                if trial is TrialState.EXPERIMENT:
                    energy += float(power[i])  # the loop counts the tick on which the experiment begins
                j = i + 1
            start = ends[-1].copy()
            k0 += m
        return "timed out"

    def _first_event(
        self,
        trial: TrialState,
        x: np.ndarray,
        y: np.ndarray,
        tilt: np.ndarray,
        progress: np.ndarray,
        elapsed: np.ndarray,
    ) -> int | None:
        """Index of the first tick at which :func:`next_state` leaves ``trial``, or None."""
        p = self.p
        hit = (np.abs(y) > p.corridor_half_width) | (tilt > p.max_tilt)
        hit |= (elapsed > p.stall_time) & (progress < p.stall_progress)
        hit |= elapsed > p.max_time
        if trial is TrialState.RUNUP:
            hit |= x >= p.runup
        elif trial is TrialState.EXPERIMENT:
            hit |= x >= p.runup + p.corridor_length
        found = np.flatnonzero(hit)
        return int(found[0]) if len(found) else None
