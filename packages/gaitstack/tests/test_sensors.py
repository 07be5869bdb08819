"""Sensors: the rgbd-camera's images against MuJoCo's own renderer, its place in a run, bad input."""

from __future__ import annotations

import json

import gaitstack
import mujoco
import numpy as np
import pytest
from gaitstack.cli import main
from gaitstack.sensors.offscreen_rgbd import OffscreenRGBD, gl_context_error

NO_GL = gl_context_error()
needs_gl = pytest.mark.skipif(NO_GL is not None, reason=NO_GL or "")

SCENE = """<mujoco><visual><global offwidth="320" offheight="240"/></visual><worldbody>
<light pos="0 0 3"/><geom name="floor" type="plane" size="5 5 .1"/>
<geom name="block" type="box" pos="1 0 .2" size=".2 .2 .2" rgba="1 0 0 1"/>
<camera name="ahead" pos="0 0 1" xyaxes="0 -1 0 0.5 0 1"/>
<camera name="down" pos="0 0 1.5" xyaxes="1 0 0 0 1 0"/></worldbody></mujoco>"""


@needs_gl
def test_one_pass_labels_and_depth_equal_the_separate_renders():
    model = mujoco.MjModel.from_xml_string(SCENE)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    renderer = mujoco.Renderer(model, 120, 160)
    renderer.update_scene(data, "ahead")
    rgb_ref = renderer.render()
    renderer.enable_depth_rendering()
    renderer.update_scene(data, "ahead")
    depth_ref = renderer.render()
    renderer.disable_depth_rendering()
    renderer.enable_segmentation_rendering()
    renderer.update_scene(data, "ahead")
    seg = renderer.render()
    renderer.close()
    frame = OffscreenRGBD(model, 0, 160, 120).render(data)
    geom_labels = np.where(seg[..., 1] == mujoco.mjtObj.mjOBJ_GEOM, seg[..., 0], -1)
    assert np.array_equal(frame["labels"], geom_labels)
    assert set(np.unique(frame["labels"])) == {-1, 0, 1}  # sky, floor, block
    hit = np.isfinite(frame["depth"])
    assert np.allclose(frame["depth"][hit], depth_ref[hit], rtol=1e-5)
    assert np.all(depth_ref[~hit] > 0.99 * model.vis.map.zfar * model.stat.extent)
    assert np.abs(frame["rgb"].astype(int) - rgb_ref.astype(int)).mean() < 1.0


@needs_gl
def test_depth_is_metric():
    """A camera 1.5 m above the floor looking straight down sees the floor 1.5 m away at its centre."""
    model = mujoco.MjModel.from_xml_string(SCENE)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    frame = OffscreenRGBD(model, 1, 160, 120).render(data)
    assert frame["depth"][60, 80] == pytest.approx(1.5, abs=2e-3)
    assert frame["labels"][60, 80] == 0


def test_an_image_larger_than_the_offscreen_buffer_is_refused():
    model = mujoco.MjModel.from_xml_string(SCENE)
    with pytest.raises(gaitstack.GaitstackError, match="larger than the model's offscreen buffer 320 x 240"):
        OffscreenRGBD(model, 0, 640, 480)


def camera_manifest(duration=1.0, params="rate_hz = 10, record_hz = 2", extra=""):
    return f"""name = "camera"
[robot]
name = "testbot"
[world]
terrain = [{{ name = "flat" }}, {{ name = "box", params = {{ position = [1.0, 0.0], size = [0.4, 0.4, 0.3] }} }}]
[controller]
name = "pd-hold"
[task]
name = "stand"
params = {{ duration = {duration} }}
[[sensors]]
name = "rgbd-camera"
id = "head"
params = {{ {params} }}
{extra}"""


@needs_gl
def test_camera_readings_reach_the_run_folder(testbot, tmp_path, capsys):
    path = tmp_path / "m.toml"
    path.write_text(camera_manifest(params="rate_hz = 10, record_hz = 2, noise = 'heavy', pitch = 20"))
    assert main(["run", str(path), "--out", str(tmp_path / "run"), "-q"]) == 0
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert metrics["sensors"]["head"]["recorded"] == 3  # t = 0, 0.5, 1.0 s
    assert max(abs(v) for v in metrics["sensors"]["head"]["tilt_deg"]) <= 3.0
    with np.load(tmp_path / "run" / "sensors" / "head.npz") as saved:
        assert saved["rgb"].shape == (3, 120, 160, 3) and saved["depth"].shape == (3, 120, 160)
        assert np.allclose(saved["t"], [0.0, 0.5, 1.0], atol=0.011)
        dropout = (saved["depth"] == 0).mean()
        assert 0.08 < dropout < 0.12  # the heavy profile's 10 %
        assert (saved["labels"] >= 0).mean() > 0.3  # the camera sees the ground and the box


class _LookingController(gaitstack.Controller):
    """Holds still; counts the camera frames it was shown (a controller reading context.sensors)."""

    seen: list = []

    def reset(self, context, state):
        self.context = context
        self.zero = np.zeros(context.robot.n_joints)
        self.q = context.robot.pose("stand")
        self.kp, self.kd = context.robot.kp, context.robot.kd

    def compute(self, state, command):
        frame = self.context.sensors["head"]
        _LookingController.seen.append(float(frame["t"]))
        return gaitstack.JointCommand(self.q, self.zero, self.kp, self.kd, self.zero)


class LookingPlugin:
    @gaitstack.hookimpl
    def gaitstack_controllers(self):
        yield gaitstack.ControllerSpec("looking", "test", factory=lambda p: _LookingController())


@needs_gl
def test_controllers_read_the_latest_frame_at_the_sensor_rate(testbot, register_plugin):
    register_plugin(LookingPlugin(), "looking-plugin")
    _LookingController.seen = []
    text = camera_manifest(duration=0.5).replace('name = "pd-hold"', 'name = "looking"')
    gaitstack.run(gaitstack.loads_manifest(text), write=False)
    frames = sorted(set(_LookingController.seen))
    assert np.allclose(frames, np.arange(0.0, 0.51, 0.1), atol=0.011)  # 10 Hz, the latest one each tick


@pytest.mark.parametrize(
    "params, expected",
    [
        ('mount_body = "head"', "mount body 'head' is not in robot 'testbot'"),
        ("width = 4096", "sensors[0].params.width"),
        ("rate_hz = 0", "sensors[0].params.rate_hz"),
        ('noise = "fog"', "sensors[0].params.noise"),
    ],
)
def test_bad_camera_parameters_are_one_paragraph_errors(testbot, tmp_path, capsys, params, expected):
    if "mount_body" in params and NO_GL is not None:
        pytest.skip(NO_GL)
    path = tmp_path / "m.toml"
    path.write_text(camera_manifest(params=params))
    code = main(["validate", str(path)])
    err = " ".join(capsys.readouterr().err.split())
    assert code == 2 and expected in err and "Traceback" not in err


def test_an_unknown_sensor_is_named(testbot, tmp_path, capsys):
    path = tmp_path / "m.toml"
    path.write_text(camera_manifest().replace('name = "rgbd-camera"', 'name = "rgbd-camra"'))
    assert main(["validate", str(path)]) == 2
    assert "Did you mean 'rgbd-camera'" in capsys.readouterr().err


@needs_gl
def test_a_collected_renderer_does_not_break_another():
    """An unclosed renderer garbage-collected while another's GL context is current must free its own
    GL objects, not the other's (they share ids)."""
    import gc

    model = mujoco.MjModel.from_xml_string(SCENE)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    first = OffscreenRGBD(model, 0, 160, 120)
    expected = first.render(data)["labels"]
    second = OffscreenRGBD(model, 0, 160, 120)
    del first
    gc.collect()
    assert np.array_equal(second.render(data)["labels"], expected)
