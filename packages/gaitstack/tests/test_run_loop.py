from __future__ import annotations

import json

import gaitstack
import mujoco
import numpy as np
import pytest
from gaitstack import api
from gaitstack.controller import Controller
from gaitstack.robot import RobotDescription
from gaitstack.sim.command_applier import CommandApplier
from gaitstack.specs import ControllerSpec, NoParams
from gaitstack.types import JointCommand
from gaitstack.world.builder import build_world
from gaitstack.world.flat import FlatGround, FlatParams


def test_pd_servo_actuators_apply_the_joint_command_law(testbot_folder):
    """tau = clip(kp (q_ref - q) + kd (qd_ref - qd) + tau_ff, +-limit), evaluated by MuJoCo."""
    robot = RobotDescription.from_folder(testbot_folder)
    world = build_world(robot, [("flat", FlatGround(FlatParams()))])
    data = world.make_data()
    rng = np.random.default_rng(1)
    data.qvel[world.indices.joint_dof] = rng.normal(size=robot.n_joints)
    applier = CommandApplier(world)
    n = robot.n_joints
    for kp_zero in (False, True):
        cmd = JointCommand(
            q=rng.normal(size=n) * 0.3,
            qd=rng.normal(size=n),
            kp=np.zeros(n) if kp_zero else rng.uniform(5, 80, n),
            kd=rng.uniform(0, 3, n),
            tau_ff=rng.normal(size=n) * 5,
        )
        applier.apply(data, cmd)
        mujoco.mj_forward(world.model, data)
        q, qd = data.qpos[world.indices.joint_qpos], data.qvel[world.indices.joint_dof]
        expected = np.clip(cmd.kp * (cmd.q - q) + cmd.kd * (cmd.qd - qd) + cmd.tau_ff, -20, 20)
        assert np.allclose(data.actuator_force[world.indices.actuators], expected, atol=1e-9)


def test_pd_hold_stands_and_writes_run_folder(testbot, manifest_text, tmp_path):
    text = manifest_text(duration=2.0)
    result = api.build(api.loads_manifest(text)).run(tmp_path / "run")
    m = result.metrics
    assert not m["fell"] and m["success"]
    assert m["drift_m"] < 0.05
    assert abs(m["final_base_height_m"] - m["nominal_base_height_m"]) < 0.03
    for name in (
        "manifest.toml",
        "metrics.json",
        "timeseries.npz",
        "velocity.png",
        "base.png",
        "footfalls.png",
        "torques.png",
    ):
        assert (tmp_path / "run" / name).is_file(), name
    stored = json.loads((tmp_path / "run" / "metrics.json").read_text())
    for key in ("fell", "success", "duration_s", "distance_m", "mean_abs_error", "max_abs_error", "realtime_factor"):
        assert key in stored
    assert set(stored["mean_abs_error"]) == {"vx", "vy", "yaw_rate"}
    assert stored["duration_s"] == pytest.approx(2.0, abs=0.003)
    series = np.load(tmp_path / "run" / "timeseries.npz", allow_pickle=False)
    assert series["q"].shape == (result.recording.n, 8)
    assert series["foot_contact"][-1].all()  # all four feet down at the end


class Limp(Controller):
    """Zero torque: the robot must collapse."""

    def compute(self, state, command):
        return JointCommand.torque(np.zeros(len(state.q)))


def test_fall_is_detected_and_ends_the_run(testbot, manifest_text, register_plugin):
    class LimpPlugin:
        @gaitstack.hookimpl
        def gaitstack_controllers(self):
            yield ControllerSpec("limp", "zero torque", factory=lambda p: Limp(), params=NoParams)

    register_plugin(LimpPlugin(), "limp-plugin")
    result = api.build(api.loads_manifest(manifest_text(controller="limp", duration=5.0))).run(write=False)
    assert result.fell and not result.success
    assert result.metrics["duration_s"] < 4.0
    assert "base height" in result.metrics["fall_reason"] or "tilt" in result.metrics["fall_reason"]


def test_track_velocity_scores_a_standing_robot_as_not_tracking(testbot, manifest_text):
    text = manifest_text(task="track-velocity", duration=3.0).replace(
        "params = { duration = 3.0 }", "params = { duration = 3.0, stand_time = 1.0, command = [0.3, 0.0, 0.0] }"
    )
    result = api.run(api.loads_manifest(text), write=False)
    m = result.metrics
    assert not m["fell"]
    assert m["mean_abs_error"]["vx"] == pytest.approx(0.3, abs=0.05)  # pd-hold cannot walk
    assert m["mean_abs_error"]["vy"] < 0.05
    assert not m["success"] and m["within_tolerance"] == {"vx": False, "vy": True, "yaw_rate": True}


def test_control_dt_must_be_multiple_of_physics_dt(testbot, manifest_text):
    text = manifest_text(extra="[run]\nphysics_dt = 0.001\ncontrol_dt = 0.0025")
    with pytest.raises(gaitstack.GaitstackError, match="whole multiple"):
        api.build(api.loads_manifest(text))


def test_overrides_set_dotted_keys(testbot, manifest_text, tmp_path):
    path = tmp_path / "m.toml"
    path.write_text(manifest_text())
    m = api.load_manifest(path, overrides={"task.params.duration": 0.5, "run.control_dt": 0.004})
    assert m.task.params.duration == 0.5 and m.run.control_dt == 0.004


def test_track_velocity_reports_lateral_drift_and_wrapped_heading_change():
    from types import SimpleNamespace

    from gaitstack.builtins.track_velocity_task import TrackVelocity, TrackVelocityParams

    task = TrackVelocity(TrackVelocityParams(duration=2.0))
    t = np.linspace(0.0, 2.0, 5)
    # start heading 3.0 rad (almost -x), ending at -3.0 rad: turned 2 pi - 6 = 0.283 rad left, not -6
    rpy = np.zeros((5, 3))
    rpy[:, 2] = [3.0, 3.1, -3.1, -3.05, -3.0]
    heading = np.array([np.cos(3.0), np.sin(3.0)])
    left = np.array([-np.sin(3.0), np.cos(3.0)])
    xy = np.outer(t, heading) + np.outer([0.0, 0.1, 0.3, 0.2, 0.25], left)  # 0.3 m to the left at most
    recording = SimpleNamespace(t=t, rpy=rpy, base_pos=np.column_stack([xy, np.full(5, 0.3)]))
    out = task.evaluate(recording, False, {"mean_abs_error": {"vx": 0.0, "vy": 0.0, "yaw_rate": 0.0}})
    assert out["lateral_drift_m"] == pytest.approx(0.3)
    assert out["heading_change_rad"] == pytest.approx(2 * np.pi - 6.0)
    assert out["heading_turned_rad"] == pytest.approx(2 * np.pi - 6.0)
    spin = SimpleNamespace(
        t=t, rpy=np.column_stack([np.zeros((5, 2)), [0.0, 2.0, -2.3, -0.1, 2.0]]), base_pos=recording.base_pos
    )
    out = task.evaluate(spin, False, {"mean_abs_error": {"vx": 0.0, "vy": 0.0, "yaw_rate": 0.0}})
    assert out["heading_turned_rad"] == pytest.approx(2 * np.pi + 2.0)  # once round and 2 rad more
    assert out["heading_change_rad"] == pytest.approx(2.0)
