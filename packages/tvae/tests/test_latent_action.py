"""Latent-action PPO: the torque law, the gait logit acting only at 2 Hz, pinned baselines, exact resume,
bad input (a TVAE of another robot, a decoder the TVAE lacks), and a tiny training whose library entry the
``latent-policy`` controller plays in the run loop exactly as the training environment stepped it."""

from __future__ import annotations

import json
import shutil
import textwrap

import mujoco
import numpy as np
import pytest
from gaitstack import GaitstackError, api
from gaitstack_primitives.env_params import CommandParams, HeightScanParams, LocomotionEnvParams
from gaitstack_tvae.latent_action import MODELS, LatentActionParams
from gaitstack_tvae.latent_action_batch import LatentActionBatch

pytest.importorskip("stable_baselines3")

ENV = LocomotionEnvParams(robot="a1", physics_dt=0.005, control_dt=0.02, init_noise=0.0)


def _batch(num_envs=4, seed=0, **latent) -> LatentActionBatch:
    return LatentActionBatch(ENV, LatentActionParams(**latent), num_envs, seed)


def test_actuators_apply_the_torque_law():
    """tau = tau_dec(z) + kp (q_stand - q + 0.2 a_aux) - kd qdot, with the decoder's torques and kp 80, kd 2."""
    batch = _batch(2)
    batch.reset()
    rng = np.random.default_rng(3)
    a = rng.uniform(-0.3, 0.3, (2, batch.action_dim))
    a[:, -1] = [-1.0, 1.0]  # robot 0 trots, robot 1 bounds
    for _ in range(5):  # move off the initial pose, so that q and qdot matter
        batch.step(a)
    m = batch.latent_map
    ctrl = batch._actuator_targets(a, None)
    assert list(m.gait) == [0, 1] and m.kp == 80.0 and m.kd == 2.0
    for i, d in enumerate(batch.datas):
        d.ctrl[batch.ix.actuators] = ctrl[i]
        mujoco.mj_forward(batch.model, d)
        q, qd = d.qpos[batch.ix.joint_qpos], d.qvel[batch.ix.joint_dof]
        tau_dec = m.decoders[("trot", "bound")[i]].run(None, {"z": (3.0 * a[i : i + 1, :16]).astype(np.float32)})[0][0]
        law = tau_dec + 80.0 * (m.q_pose - q + 0.2 * a[i, 16:28]) - 2.0 * qd
        limit = batch.model.actuator_forcerange[batch.ix.actuators, 1]
        assert np.allclose(d.actuator_force[batch.ix.actuators], np.clip(law, -limit, limit), atol=1e-4)
        assert np.abs(tau_dec).max() > 1.0  # the decoder contributes


def test_the_logit_changes_the_gait_only_every_half_second():
    batch = _batch(4)
    batch.reset()
    rng = np.random.default_rng(0)
    gaits, logits = [], []
    for _ in range(100):  # 2 s at 50 Hz: decisions at steps 0, 25, 50, 75
        a = np.zeros((4, batch.action_dim))
        a[:, -1] = rng.normal(size=4)
        logits.append(a[:, -1].copy())
        gaits.append(batch.step(a)[4]["gait"])
    gaits, logits = np.array(gaits), np.array(logits)
    changed = np.flatnonzero(np.any(gaits[1:] != gaits[:-1], axis=1)) + 1
    assert len(changed) > 0 and set(changed) <= {25, 50, 75}
    for k in (0, 25, 50, 75):
        assert np.array_equal(gaits[k], (logits[k] > 0).astype(int))
        assert np.all(gaits[k : k + 25] == gaits[k])


def test_a_pinned_gait_ignores_the_logit():
    batch = _batch(2, gait_mode="bound")
    batch.reset()
    for _ in range(30):
        a = np.zeros((2, batch.action_dim))
        a[:, -1] = -1.0
        assert np.all(batch.step(a)[4]["gait"] == 1)


def test_observation_and_action_sizes():
    batch = _batch(1)
    obs = batch.reset()
    assert batch.action_dim == 16 + 12 + 1
    assert obs.shape == (1, batch.obs_spec.size) and list(batch.obs_spec.blocks)[-3:] == [
        "gait",
        "gait_clock",
        "gait_hold",
    ]
    assert batch.obs_spec.blocks["last_action"] == 29


def test_exact_resume_of_the_latent_batch():
    rng = np.random.default_rng(1)
    actions = rng.uniform(-1, 1, (60, 3, 29))
    a, b = _batch(3, seed=5), _batch(3, seed=9)
    a.reset()
    for k in range(20):
        a.step(actions[k])
    b.set_state(a.get_state())
    for k in range(20, 60):
        oa, ra, *_ = a.step(actions[k])
        ob, rb, *_ = b.step(actions[k])
        assert np.array_equal(oa, ob) and np.array_equal(ra, rb)
        assert np.array_equal(a.latent_map.gait, b.latent_map.gait)


def test_a_tvae_of_another_robot_or_without_the_gait_is_refused(tmp_path):
    folder = tmp_path / "tvae"
    shutil.copytree(MODELS / "a1", folder)
    record = json.loads((folder / "tvae.json").read_text())
    (folder / "tvae.json").write_text(json.dumps(record | {"robot": "aliengo"}))
    with pytest.raises(GaitstackError) as err:
        _batch(1, model=str(folder))
    assert "'aliengo'" in str(err.value) and "'a1'" in str(err.value)
    (folder / "tvae.json").write_text(json.dumps(record | {"gaits": ["trot"]}))
    with pytest.raises(GaitstackError) as err:
        _batch(1, model=str(folder))
    assert "bound" in str(err.value) and "trot" in str(err.value)
    _batch(1, model=str(folder), gait_mode="trot")  # a trot-only TVAE still runs the trot baseline


TRAIN = textwrap.dedent("""\
    name = "train-latent-tiny"
    seed = 2
    [robot]
    name = "a1"
    [controller]
    name = "latent-policy"
    params = {{ name = "a1-latent-tiny" }}
    [task]
    name = "tvae-latent-ppo"
    [task.params]
    total_timesteps = 2048
    checkpoint_every = 1024
    library = "{library}"
    [task.params.env]
    episode_s = 2.0
    init_noise = 0.0
    height_scan = {{ x_range = [-0.2, 0.4], y_range = [-0.1, 0.1], spacing = 0.2 }}
    [task.params.ppo]
    n_envs = 8
    n_steps = 64
    batch_size = 256
    n_epochs = 1
    net_arch = [32, 32]
    """)


@pytest.fixture(scope="module")
def tiny_teacher(tmp_path_factory):
    """A latent-action policy trained for 2048 samples: (folder, the job's metrics)."""
    out = tmp_path_factory.mktemp("latent")
    metrics = api.run_job(api.loads_manifest(TRAIN.format(library=out / "library")), out=out / "run")
    return out / "library" / "a1-latent-tiny", metrics | {"out": out}


@pytest.mark.slow
def test_tiny_training_and_the_latent_policy_controller_agree_with_the_environment(tiny_teacher):
    from gaitstack_primitives.gait_library import find_primitive
    from gaitstack_primitives.policy_export import OnnxPolicy

    folder, metrics = tiny_teacher
    assert metrics["timesteps"] >= 2048
    assert {p.name for p in folder.iterdir()} >= {
        "policy.onnx",
        "primitive.json",
        "tvae.json",
        "decoder_trot.onnx",
        "decoder_bound.onnx",
    }
    meta = find_primitive(str(folder)).meta
    assert meta["latent"]["gait_mode"] == "adaptive" and meta["latent"]["kp"] == 80.0
    assert meta["observation"]["height_scan"] == 4 * 2  # x -0.2, 0, 0.2, 0.4 by y -0.1, 0.1
    from gaitstack_primitives.learning_curve_csv import read_learning_curve

    curve = read_learning_curve(folder / "learning_curve.csv")
    assert curve and all(0.0 <= row["mean/gait"] <= 1.0 for row in curve)  # the bound's share per rollout
    # the ONNX policy in the training environment and the controller in the run loop: the same path
    policy = OnnxPolicy(folder / "policy.onnx")
    env = ENV.model_copy(
        update={
            "commands": CommandParams(mode="fixed", fixed=(0.5, 0.0, 0.0)),
            "height_scan": HeightScanParams(x_range=(-0.2, 0.4), y_range=(-0.1, 0.1), spacing=0.2),
        }
    )
    batch = LatentActionBatch(env, LatentActionParams(), 1, 0)
    obs = batch.reset()
    xs = []
    for _ in range(50):
        obs, _, term, _, _ = batch.step(policy(obs))
        xs.append(batch.qpos[0, :3].copy())
        if term[0]:
            break
    _assert_run_loop_walks(run_manifest(folder, 1.0), xs)
    # the same command with a larger budget continues the run from its checkpoint
    out = metrics["out"]
    text = TRAIN.format(library=out / "library-more").replace("total_timesteps = 2048", "total_timesteps = 3072")
    more = api.run_job(api.loads_manifest(text), out=out / "run")
    assert more["resumed_from"] == metrics["timesteps"] and more["timesteps"] >= 3072
    with pytest.raises(GaitstackError, match="latent-action policy"):
        api.run(
            api.loads_manifest(
                textwrap.dedent("""\
                name = "wrong"
                [robot]
                name = "a1"
                [controller]
                name = "latent-policy"
                params = { name = "aliengo-trot-gated" }
                [task]
                name = "track-velocity"
                params = { duration = 0.5, stand_time = 0.0 }
                """)
            ),
            write=False,
        )


STUDENT = textwrap.dedent("""\
    name = "student-tiny"
    seed = 0
    [robot]
    name = "a1"
    [controller]
    name = "pd-hold"
    [task]
    name = "tvae-student"
    [task.params]
    teacher = "{teacher}"
    iterations = 5
    n_envs = 4
    steps = 50
    chunk = 10
    minibatch = 8
    epochs = 6
    depth_every = 2
    hidden = 32
    depth = {{ rows = 6, cols = 8 }}
    lidar = {{ bins = 9, first = 0.6, spacing = 0.5 }}
    [task.params.env]
    episode_s = 2.0
    init_noise = 0.0
    height_scan = {{ x_range = [-0.2, 0.4], y_range = [-0.1, 0.1], spacing = 0.2 }}
    """)


@pytest.mark.slow
def test_dagger_student_learns_the_teachers_actions_and_exports_onnx(tiny_teacher, tmp_path):
    folder, _ = tiny_teacher
    manifest = api.loads_manifest(STUDENT.format(teacher=folder))
    metrics = api.run_job(manifest, out=tmp_path / "student")
    history = json.loads((tmp_path / "student" / "history.json").read_text())
    assert [row["iteration"] for row in history] == [0, 1, 2, 3, 4]
    # on-policy error of the fresh rollout before training on it: the untrained student's first, then falling
    assert history[-1]["on_policy_action_mse"] < 0.5 * history[0]["on_policy_action_mse"]
    assert metrics["onnx_vs_torch"] < 1e-5
    record = json.loads((tmp_path / "student" / "student.json").read_text())
    blocks = record["teacher_blocks"]
    assert len(record["proprio_columns"]) == sum(blocks.values()) - blocks["base_height"] - 3 - blocks["height_scan"]
    _student_runs_in_the_run_loop_as_in_its_environment(tmp_path / "student", manifest)
    # a resumed run continues at the next iteration
    more = api.run_job(manifest, out=tmp_path / "student", budget=6, resume=True)
    assert json.loads((tmp_path / "student" / "history.json").read_text())[-1]["iteration"] == 5
    assert more["iterations"] == 6


def test_the_student_refuses_a_joint_target_teacher(tmp_path):
    manifest = api.loads_manifest(STUDENT.format(teacher="aliengo-trot-gated"))
    with pytest.raises(GaitstackError, match="not a latent-action policy"):
        api.run_job(manifest, out=tmp_path / "student")


def _student_runs_in_the_run_loop_as_in_its_environment(folder, manifest):
    """The student's ONNX in the training environment (its inputs as DAgger built them) and the latent-policy
    controller with the depth-rays and terrain-lidar sensors in the run loop: the same base path."""
    from gaitstack_tvae.onnx_session import onnx_session
    from gaitstack_tvae.student_dagger import StudentInputs

    p = manifest.task.params
    record = json.loads((folder / "student.json").read_text())
    env = p.env.model_copy(update={"robot": "a1", "commands": CommandParams(mode="fixed", fixed=(0.5, 0.0, 0.0))})
    batch = LatentActionBatch(env, LatentActionParams.from_record(record["latent"], model=str(folder)), 1, 0)
    inputs = StudentInputs(batch, p)
    session = onnx_session(folder / "student.onnx")
    obs = batch.reset()
    proprio, depth, lidar = inputs.read(obs, np.ones(1, bool))
    h = np.zeros((1, 1, record["hidden"]), np.float32)
    xs = []
    for _ in range(40):
        feed = {"proprio": proprio, "depth": depth.reshape(1, 6, 8), "lidar": lidar, "h": h}
        a, h = session.run(None, feed)
        obs, _, term, _, _ = batch.step(a)
        xs.append(batch.qpos[0, :3].copy())
        if term[0]:
            break
        proprio, depth, lidar = inputs.read(obs, np.zeros(1, bool))
    sensors = textwrap.dedent("""\
        [[sensors]]
        name = "depth-rays"
        id = "depth"
        params = { rows = 6, cols = 8, rate_hz = 10.0 }
        [[sensors]]
        name = "terrain-lidar"
        id = "lidar"
        params = { bins = 9, first = 0.6, spacing = 0.5, rate_hz = 50.0 }
        """)
    text = run_manifest(folder, 0.8, sensors)
    _assert_run_loop_walks(text, xs)
    without = text.replace('name = "terrain-lidar"', 'name = "lidar-2d"').replace(
        "params = { bins = 9, first = 0.6, spacing = 0.5, rate_hz = 50.0 }", ""
    )
    with pytest.raises(GaitstackError, match="terrain-lidar"):
        api.run(api.loads_manifest(without), write=False)


def run_manifest(folder, duration: float, sensors: str = "") -> str:
    """a1 playing the latent-policy ``folder`` at 0.5 m/s from the start, falls not stopping the run."""
    return (
        textwrap.dedent(f"""\
        name = "latent-run"
        [robot]
        name = "a1"
        [controller]
        name = "latent-policy"
        params = {{ name = "{folder}" }}
        [task]
        name = "track-velocity"
        params = {{ duration = {duration}, stand_time = 0.0, command = [0.5, 0.0, 0.0] }}
        [run]
        physics_dt = 0.005
        control_dt = 0.02
        detect_falls = false
        """)
        + sensors
    )


def _assert_run_loop_walks(text: str, xs: list) -> None:
    """The run loop's base path over the steps the environment took (xs, base positions) within 1 cm of it."""
    run = api.run(api.loads_manifest(text), write=False)
    walked = run.recording.base_pos[1 : len(xs) + 1]
    assert len(walked) > 10
    assert np.max(np.abs(walked - np.array(xs)[: len(walked)])) < 0.01
