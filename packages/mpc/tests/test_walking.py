"""Closed-loop walking of a1 and aliengo under convex-mpc in MuJoCo (bounded scenario tests)."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest
from gaitstack import api
from gaitstack_mpc.qp_solvers import SolveResult


def manifest(
    gait="trot",
    command=(0.3, 0.0, 0.0),
    duration=5.0,
    robot="a1",
    extra="",
    terrain='[{ name = "flat" }]',
    task_extra="",
):
    return textwrap.dedent(f"""\
        name = "walk-{gait}"
        [robot]
        name = "{robot}"
        [world]
        terrain = {terrain}
        [controller]
        name = "convex-mpc"
        params = {{ gait = "{gait}"{extra} }}
        [task]
        name = "track-velocity"
        params = {{ duration = {duration}, stand_time = 1.0, command = [{command[0]}, {command[1]}, {command[2]}]{task_extra} }}
        """)


def walk(**kwargs):
    return api.run(api.loads_manifest(manifest(**kwargs)), write=False)


@pytest.mark.slow
@pytest.mark.parametrize("gait", ["trot", "crawl", "bound", "pace", "gallop"])
def test_every_gait_walks_at_0_3(gait):
    result = walk(gait=gait, duration=4.0)
    m = result.metrics
    assert not m["fell"], m["fall_reason"]
    assert m["mean_abs_error"]["vx"] < 0.05
    assert m["lateral_drift_m"] < 0.1
    assert m["distance_m"] > 0.3 * 3.0 * 0.8  # 3 s of 0.3 m/s, within 20 %
    assert m["controller"]["failures"] == 0
    assert m["controller"]["contact_agreement"] > 0.8


@pytest.mark.slow
def test_trot_tracks_lateral_and_turning_commands():
    lateral = walk(command=(0.0, 0.3, 0.0), duration=4.0).metrics
    assert not lateral["fell"] and lateral["mean_abs_error"]["vy"] < 0.05
    turning = walk(command=(0.0, 0.0, 0.5), duration=4.0).metrics
    assert not turning["fell"] and turning["mean_abs_error"]["yaw_rate"] < 0.1


@pytest.mark.slow
def test_gait_switch_while_walking():
    extra = ', gait_schedule = [{ time = 2.0, gait = "crawl" }, { time = 3.5, gait = "trot" }]'
    result = walk(extra=extra, duration=5.0)
    m = result.metrics
    assert not m["fell"] and m["controller"]["gait_switches"] == 2
    assert m["mean_abs_error"]["vx"] < 0.06


@pytest.mark.slow
def test_solver_failures_fall_back_and_are_counted(monkeypatch):
    """Every third solve fails: the controller keeps walking on previous forces and counts them."""
    stack = api.build(api.loads_manifest(manifest(duration=3.0)))
    calls = {"n": 0}
    original = None

    def flaky(inst):
        calls["n"] += 1
        if calls["n"] % 3 == 0:
            return SolveResult(np.zeros((inst.horizon, 12)), "primal infeasible", False, 0, 0.0, 0.0)
        return original(inst)

    from gaitstack_mpc import convex_mpc_controller

    real_reset = convex_mpc_controller.ConvexMPC.reset

    def reset(self, context, state):
        nonlocal original
        real_reset(self, context, state)
        original = self.solver.solve
        monkeypatch.setattr(self.solver, "solve", flaky)

    monkeypatch.setattr(convex_mpc_controller.ConvexMPC, "reset", reset)
    m = stack.run(write=False).metrics
    assert not m["fell"]
    assert m["controller"]["failures"] == calls["n"] // 3 > 50
    assert m["controller"]["statuses"]["primal infeasible"] == m["controller"]["failures"]


def _run_with_solver_dead_after(t_dead: float, monkeypatch, **kwargs):
    """A walking run whose every QP solve fails (status 'primal infeasible') from ``t_dead`` on."""
    from gaitstack_mpc import convex_mpc_controller

    real_reset = convex_mpc_controller.ConvexMPC.reset
    clock = {"t": 0.0}
    real_compute = convex_mpc_controller.ConvexMPC.compute

    def compute(self, state, command):
        clock["t"] = state.t
        return real_compute(self, state, command)

    def reset(self, context, state):
        real_reset(self, context, state)
        original = self.solver.solve

        def dying(inst):
            if clock["t"] >= t_dead:
                return SolveResult(np.zeros((inst.horizon, 12)), "primal infeasible", False, 0, 0.0, 0.0)
            return original(inst)

        monkeypatch.setattr(self.solver, "solve", dying)

    monkeypatch.setattr(convex_mpc_controller.ConvexMPC, "reset", reset)
    monkeypatch.setattr(convex_mpc_controller.ConvexMPC, "compute", compute)
    return api.run(api.loads_manifest(manifest(**kwargs)), write=False)


@pytest.mark.slow
@pytest.mark.parametrize("gait", ["trot", "bound"])
def test_a_dead_solver_falls_back_to_a_stand_that_holds(gait, monkeypatch):
    """The QP fails every time from 2 s on (the robot mid-gait at 0.3 m/s): the controller holds the
    stand pose under PD with the weight shared on the feet, the robot stays up for the 3 s left, and
    the metrics carry the solver's real status; with the fallback off (fallback_after = 0, the old
    behaviour: reuse the last forces) the same run falls."""
    run = _run_with_solver_dead_after(2.0, monkeypatch, gait=gait, duration=5.0)
    m, c = run.metrics, run.metrics["controller"]
    assert not m["fell"], m
    assert c["fallback_entries"] == 1 and c["fallback_s"] == pytest.approx(3.0, abs=0.1)
    assert c["statuses"]["primal infeasible"] == c["failures"] > 50
    z = run.recording.base_pos[:, 2]
    assert abs(z[-1] - 0.30) < 0.06  # a1's stand height, not a heap on the floor
    off = _run_with_solver_dead_after(2.0, monkeypatch, gait=gait, duration=5.0, extra=", fallback_after = 0")
    assert off.metrics["fell"]


@pytest.mark.slow
def test_aliengo_trots_at_0_5():
    m = walk(robot="aliengo", command=(0.5, 0.0, 0.0), duration=4.0).metrics
    assert not m["fell"] and m["mean_abs_error"]["vx"] < 0.05


def test_unknown_gait_is_a_manifest_error():
    from gaitstack.errors import ManifestError

    with pytest.raises(ManifestError, match="unknown gait 'trott'.*did you mean 'trot'"):
        api.loads_manifest(manifest(gait="trott"))
