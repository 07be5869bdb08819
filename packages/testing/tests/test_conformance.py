from __future__ import annotations

import gaitstack
import numpy as np
from gaitstack.controller import Controller
from gaitstack.types import JointCommand
from gaitstack_testing import check_component, check_components


def test_every_shipped_component_conforms(tmp_path):
    trajectory = tmp_path / "traj.npz"
    np.savez(trajectory, joint_names=np.array(["FR_thigh_joint"]), q=np.full((10, 1), 0.8), fps=10.0)
    report = check_components(
        robot="a1",
        params={("controllers", "joint-replay"): {"file": str(trajectory)}},
        robots={("controllers", "rhex-clock"): "rhex", ("controllers", "ctrnn-oscillator"): "quadruped-ctrnn"},
    )
    assert report.ok, report.summary()
    checked = {(r.kind, r.name) for r in report.results if r.status == "passed"}
    assert {
        ("robots", "a1"),
        ("robots", "humanoid22"),
        ("terrains", "stairs"),
        ("terrains", "heightfield"),
        ("controllers", "pd-hold"),
        ("controllers", "joint-replay"),
        ("tasks", "track-velocity"),
    } <= checked


class WrongShape(Controller):
    def compute(self, state, command):
        return JointCommand.torque(np.zeros(3))  # a1 has 12 joints


class Explodes(Controller):
    def compute(self, state, command):
        raise RuntimeError("controller bug")


def test_conformance_catches_broken_components(gaitstack_register_plugin):
    class Broken:
        @gaitstack.hookimpl
        def gaitstack_controllers(self):
            yield gaitstack.ControllerSpec("wrong-shape", "bad", factory=lambda p: WrongShape())
            yield gaitstack.ControllerSpec("explodes", "bad", factory=lambda p: Explodes())

    gaitstack_register_plugin(Broken(), "broken-test", distribution="gaitstack-broken-test")
    report = check_components(kinds=["controllers"], only_providers={"gaitstack-broken-test"})
    failed = {r.name: r.detail for r in report.failed()}
    assert set(failed) == {"wrong-shape", "explodes"}
    assert "shape (3,), expected (12,)" in failed["wrong-shape"]
    assert "controller bug" in failed["explodes"]


def test_required_params_without_example_are_skipped():
    result = check_component("controllers", "joint-replay")
    assert result.status == "skipped"


def test_register_fixture_unregisters(gaitstack_register_plugin, gaitstack_registry):
    class P:
        @gaitstack.hookimpl
        def gaitstack_tasks(self):
            yield gaitstack.TaskSpec("fixture-task", "t", factory=lambda p: None)

    gaitstack_register_plugin(P(), "fixture-p")
    assert "fixture-task" in gaitstack_registry.specs("tasks")


def test_conformance_compares_height_at_with_the_built_geometry(gaitstack_register_plugin):
    """A terrain that builds a 0.1 m box but claims 5 m everywhere fails the check; an honest one passes."""
    import gaitstack

    class Box(gaitstack.Terrain):
        def __init__(self, claim):
            self.claim = claim

        def add_to(self, spec, rng, prefix):
            gaitstack.add_static_box(spec, f"{prefix}box", (0.0, 0.0, 0.05), (3.0, 3.0, 0.05), mu=1.0)

        def height_at(self, x, y):
            return self.claim if self.claim is not None else (0.1 if abs(x) <= 3.0 and abs(y) <= 3.0 else float("-inf"))

    class P:
        @gaitstack.hookimpl
        def gaitstack_terrains(self):
            yield gaitstack.TerrainSpec("liar-box", "claims 5 m", factory=lambda p: Box(5.0))
            yield gaitstack.TerrainSpec("honest-box", "claims what it builds", factory=lambda p: Box(None))

    gaitstack_register_plugin(P(), "height-test")
    from gaitstack_testing.conformance import terrain_height_mismatch

    message = terrain_height_mismatch("a1", "liar-box", {})
    assert "height_at disagrees with the built geometry" in message and "height_at 5.000 m" in message
    assert terrain_height_mismatch("a1", "honest-box", {}) == ""
