"""Humanoid imitation in the locomotion environment: the reference on the control grid, reference
state initialisation, the phase clock (wraps, restarts, follows the command), the method's
observation, check_env, and clear errors for a reference or robot that do not match."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from gaitstack.errors import GaitstackError
from gaitstack_primitives.env_params import LocomotionEnvParams
from gaitstack_primitives.locomotion_batch import LocomotionBatch
from gaitstack_primitives.locomotion_env import LocomotionEnv
from gaitstack_primitives.reference_curriculum import ReferenceCurriculum
from gymnasium.utils.env_checker import check_env

WALK = dict(
    robot="humanoid22",
    reference="walk",
    observation="imitation",
    physics_dt=0.002,
    control_dt=0.02,
    action_scale=0.3,
    episode_s=10.0,
    init_noise=0.0,
    rewards={"imitation_tracking": {"weight": 1.0, "params": {"l_legs": 2.0}}},
    commands={"mode": "fixed", "fixed": (0.96, 0.0, 0.0)},
)


def _params(**kw) -> LocomotionEnvParams:
    return LocomotionEnvParams.model_validate(WALK | kw)


def test_reference_is_cyclic_on_the_control_grid_with_contacts_from_the_robot():
    batch = LocomotionBatch(_params(), 1)
    ref = batch.reference
    assert ref.samples == round(ref.period_s / 0.02)
    assert ref.speed == pytest.approx(0.96, abs=0.05)  # the DeepMimic walk, ~1 m/s
    # closing the cycle: the step over the seam is no larger than the largest step inside it
    steps = np.abs(np.diff(ref.q, axis=0)).max()
    assert np.abs(ref.q[0] - ref.q[-1]).max() <= steps + 1e-9
    # a walk: each foot is in stance for 50-70 % of the cycle, never both in the air
    share = ref.foot_contact.mean(axis=0)
    assert np.all((share > 0.45) & (share < 0.75)) and ref.foot_contact.any(axis=1).all()


def test_reference_state_initialisation_starts_on_the_reference():
    batch = LocomotionBatch(_params(imitation={"reference_init": 1.0}), 4, seed=3)
    batch.reset()
    k = batch._ref_index()
    q = batch.qpos[:, batch.ix.joint_qpos]
    assert np.allclose(q, batch.reference.q[k], atol=1e-9)
    assert np.allclose(batch.qpos[:, batch.ix.base_qpos + 2], batch.reference.root_height[k])
    assert len(set(np.round(batch.phase_s, 6))) == 4  # random phases


def test_phase_wraps_and_restarts_and_follows_the_command():
    batch = LocomotionBatch(_params(imitation={"reference_init": 0.0}, episode_s=100.0), 2, seed=0)
    batch.reset()
    assert np.all(batch.phase_s == 0.0)
    ref = batch.reference
    steps = int(round(1.5 * ref.period_s / batch.control_dt))
    angles = []
    for _ in range(steps):
        batch.step(np.zeros((2, batch.n)))
        angles.append(batch._phase()[0])
    angles = np.array(angles)
    # at the clip's own speed the clock runs at rate 1 and wraps once in 1.5 cycles
    rate = batch._phase_rate()[0]
    assert rate == pytest.approx((0.96 / ref.speed) ** 0.5, rel=1e-6)
    assert np.sum(np.diff(angles) < 0) == 1
    assert np.all((angles >= 0) & (angles < 2 * np.pi))
    batch.reset(np.array([True, False]))
    assert batch.phase_s[0] == 0.0 and batch.phase_s[1] > 0.0
    # a slower command slows the cadence (square-root law, clipped to rate_range)
    batch.command[:] = (0.24, 0.0, 0.0)
    assert batch._phase_rate()[0] == pytest.approx(max(0.5, (0.24 / ref.speed) ** 0.5))


def test_residual_action_zero_targets_the_reference():
    batch = LocomotionBatch(_params(), 1)
    batch.reset()
    batch.step(np.zeros((1, batch.n)))
    k = batch._ref_index()
    assert np.allclose(batch.datas[0].ctrl[batch.ix.actuators], batch.reference.q[k])


def test_stride_law_scales_the_reference_to_walk_at_the_commanded_speed():
    """cadence_exponent 0.5 + stride_exponent 0.5: at 0.55 m/s the clip's excursions shrink by
    sqrt(0.55 / v_ref) about their cycle means, in the PD targets and in the reference-state start,
    and cadence x stride x v_ref is the command; at the clip's speed nothing changes."""
    law = {"cadence_exponent": 0.5, "stride_exponent": 0.5, "rate_range": (0.5, 1.5), "reference_init": 1.0}
    batch = LocomotionBatch(_params(imitation=law, commands={"mode": "fixed", "fixed": (0.55, 0.0, 0.0)}), 2, seed=1)
    batch.reset()
    ref = batch.reference
    s = (0.55 / ref.speed) ** 0.5
    mean = ref.q.mean(axis=0)
    k = batch._ref_index()
    assert np.allclose(batch.qpos[:, batch.ix.joint_qpos], mean + s * (ref.q[k] - mean), atol=1e-9)
    batch.step(np.zeros((2, batch.n)))
    k = batch._ref_index()
    assert np.allclose(batch.datas[0].ctrl[batch.ix.actuators], mean + s * (ref.q[k[0]] - mean))
    assert batch._phase_rate()[0] * batch._stride()[0] * ref.speed == pytest.approx(0.55)
    assert np.ptp(batch._ref_q(np.arange(ref.samples), np.full(ref.samples, s)), axis=0) == pytest.approx(
        s * np.ptp(ref.q, axis=0)
    )
    at_clip = LocomotionBatch(_params(imitation=law, commands={"mode": "fixed", "fixed": (ref.speed, 0.0, 0.0)}), 1)
    at_clip.reset()
    at_clip.step(np.zeros((1, at_clip.n)))
    assert np.allclose(at_clip.datas[0].ctrl[at_clip.ix.actuators], ref.q[at_clip._ref_index()[0]])


def test_stride_law_on_chosen_joints_only():
    """stride_joints: the hips' and shoulders' pitch excursions scale, every other joint is the clip's."""
    law = {"cadence_exponent": 0.5, "stride_exponent": 0.5, "stride_joints": ("hip_pitch", "shoulder_pitch")}
    batch = LocomotionBatch(_params(imitation=law, commands={"mode": "fixed", "fixed": (0.55, 0.0, 0.0)}), 1)
    batch.reset()
    ref, names = batch.reference, batch.robot.joint_names
    s = (0.55 / ref.speed) ** 0.5
    q = batch._ref_q(np.arange(ref.samples), np.full(ref.samples, s))
    for j, name in enumerate(names):
        want = s * np.ptp(ref.q[:, j]) if name.endswith(("hip_pitch", "shoulder_pitch")) else np.ptp(ref.q[:, j])
        assert np.ptp(q[:, j]) == pytest.approx(want), name
    assert sum(n.endswith(("hip_pitch", "shoulder_pitch")) for n in names) == 4


def test_reference_state_start_with_a_shorter_stride_keeps_the_feet_on_the_floor():
    """A shorter stride with the clip's pelvis height would sink the stance foot (2-3.5 cm at 0.55 m/s):
    the reference-state start lifts the body so that the feet reach as low as the clip's do."""
    law = {"cadence_exponent": 0.5, "stride_exponent": 0.5, "stride_joints": ("hip_pitch",), "reference_init": 1.0}
    for vx in (0.55, 0.96):
        batch = LocomotionBatch(_params(imitation=law, commands={"mode": "fixed", "fixed": (vx, 0.0, 0.0)}), 8, seed=2)
        batch.reset()
        clip = LocomotionBatch(_params(imitation={"reference_init": 1.0}), 8, seed=2)
        clip.reset()
        for i in range(8):
            low = batch._lowest_foot_point(batch.datas[i])
            clip.phase_s[i] = batch.phase_s[i]
            d = clip.datas[i]
            clip._reference_state(d, int(clip.reference.index(batch.phase_s[i : i + 1])[0]))
            assert low == pytest.approx(clip._lowest_foot_point(d), abs=1e-6), (vx, i)


def test_reference_state_start_moves_at_the_commanded_speed():
    """At a slow command the reference-state start has the speed laws' velocities, not the clip's: the
    pelvis forward at cadence x stride x the clip's (the command), the joints at the cadence."""
    law = {"cadence_exponent": 0.5, "stride_exponent": 0.5, "stride_joints": ("hip_pitch",), "reference_init": 1.0}
    batch = LocomotionBatch(_params(imitation=law, commands={"mode": "fixed", "fixed": (0.55, 0.0, 0.0)}), 8, seed=3)
    batch.reset()
    ref, ix = batch.reference, batch.ix
    rate, stride = batch._phase_rate()[0], batch._stride()[0]
    assert rate * stride * ref.speed == pytest.approx(0.55)
    knees = [j for j, name in enumerate(batch.robot.joint_names) if name.endswith("knee")]
    for i in range(8):
        k = int(ref.index(batch.phase_s[i : i + 1])[0])
        v = batch.datas[i].qvel
        assert v[ix.base_dof] == pytest.approx(rate * stride * ref.root_lin_vel[k, 0])
        assert v[ix.base_dof + 1 : ix.base_dof + 6] == pytest.approx(
            rate * np.concatenate([ref.root_lin_vel[k, 1:], ref.root_ang_vel[k]])
        )
        assert v[ix.joint_dof][knees] == pytest.approx(rate * ref.qd[k][knees])
    forward = [batch.datas[i].qvel[ix.base_dof] for i in range(8)]
    assert np.mean(forward) == pytest.approx(0.55, abs=0.15)  # the clip's 0.96 before


@pytest.mark.filterwarnings("ignore:.*observation space (minimum|maximum) value is:UserWarning")
def test_imitation_env_passes_check_env_with_the_methods_observation():
    env = LocomotionEnv(_params())
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    n = 22
    assert obs.shape == (2 + 3 * n + 3 + 4 + 2,) and env.action_space.shape == (n,)
    blocks = env.batch.obs_spec.blocks
    assert list(blocks) == ["command", "joint_pos", "joint_vel", "last_action", "base_ang_vel", "base_quat", "phase"]
    quat = obs[2 + 3 * n + 3 : 2 + 3 * n + 7]
    assert np.linalg.norm(quat) == pytest.approx(1.0, abs=1e-5) and quat[0] >= 0


def test_reference_for_another_robot_is_refused_naming_both(tmp_path: Path):
    src = Path(LocomotionBatch(_params(), 1).reference.path)
    with np.load(src) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["robot"] = np.array("g1")
    other = tmp_path / "g1-walk.npz"
    np.savez(other, **arrays)
    with pytest.raises(GaitstackError) as err:
        LocomotionBatch(_params(reference=str(other)), 1)
    assert "'g1'" in str(err.value) and "'humanoid22'" in str(err.value)


def test_unknown_reference_name_lists_the_robots_references():
    with pytest.raises(GaitstackError) as err:
        LocomotionBatch(_params(reference="wlak"), 1)
    assert "walk" in str(err.value)


IMITATION_TRAIN = """\
name = "train-humanoid-tiny"
seed = 0
[robot]
name = "humanoid22"
[controller]
name = "primitive"
params = {{ name = "humanoid22-tiny" }}
[task]
name = "train-primitive"
[task.params]
total_timesteps = {total}
checkpoint_every = 8192
state_dir = "{state}"
library = "{library}"
[task.params.env]
reference = "walk"
observation = "imitation"
physics_dt = 0.002
control_dt = 0.02
action_scale = 0.3
episode_s = 4.0
init_noise = 0.02
commands = {{ mode = "uniform", segment_s = 2.0, vx_range = [0.5, 1.0], yaw_rate_range = [-0.3, 0.3] }}
kp = {{ left_leg = [150, 150, 150, 200, 60, 40], right_leg = [150, 150, 150, 200, 60, 40], waist = [200, 200], left_arm = [40, 40, 20, 20], right_arm = [40, 40, 20, 20] }}
kd = {{ left_leg = [2, 2, 2, 4, 2, 2], right_leg = [2, 2, 2, 4, 2, 2], waist = [5, 5], left_arm = [1, 1, 1, 1], right_arm = [1, 1, 1, 1] }}
[task.params.env.rewards]
imitation_tracking = {{ weight = 0.5, params = {{ l_legs = 2.0, l_arms = 0.5, l_waist = 1.0 }} }}
imitation_shaping = {{ weight = 0.5, params = {{ l_legs = 2.0, l_arms = 0.5, l_waist = 1.0, gamma = 0.99 }} }}
base_stability = {{ weight = 0.1, params = {{ sigma = 0.3 }} }}
terminal = -5.0
[task.params.ppo]
n_envs = 16
n_steps = 64
batch_size = 512
n_epochs = 5
net_arch = [128, 128]
activation = "elu"
"""


@pytest.fixture(scope="module")
def imitation_run(tmp_path_factory):
    from gaitstack import api

    pytest.importorskip("stable_baselines3")
    out = tmp_path_factory.mktemp("imitation")
    text = IMITATION_TRAIN.format(total=98304, state=out / "state", library=out / "library")
    metrics = api.run_job(api.loads_manifest(text), out=out / "run")
    return out, metrics


@pytest.mark.slow
def test_tiny_imitation_training_raises_the_imitation_reward(imitation_run):
    out, metrics = imitation_run
    rows = [line.split(",") for line in (out / "library/humanoid22-tiny/learning_curve.csv").read_text().splitlines()]
    header, rows = rows[0], rows[1:]
    length = np.array([float(r[header.index("ep_length_s")]) for r in rows])
    tracking = np.array([float(r[header.index("term/imitation_tracking")]) for r in rows])  # per episode
    per_step = tracking / (length / 0.02)
    assert len(rows) >= 50
    # the imitation term per step rises (0.18 -> 0.24 here) and episodes get longer (0.71 -> 0.82 s)
    assert per_step[-10:].mean() > 1.2 * per_step[:10].mean(), (per_step[:10].mean(), per_step[-10:].mean())
    assert length[-10:].mean() > 1.1 * length[:10].mean(), (length[:10].mean(), length[-10:].mean())
    meta = (out / "library/humanoid22-tiny/primitive.json").read_text()
    assert '"layout": "imitation"' in meta


@pytest.mark.slow
def test_resumed_imitation_training_continues_the_same_run(imitation_run):
    from gaitstack import api

    out, first = imitation_run
    state = out / "state"
    assert sorted(p.name for p in state.iterdir()) == [
        "environments.npz",
        "learning_curve.csv.gz",
        "normalizer.npz",
        "state.json",
        "tensors.safetensors",
    ]
    from gaitstack_primitives.learning_curve_csv import read_learning_curve

    old_curve = read_learning_curve(state / "learning_curve.csv.gz")
    text = IMITATION_TRAIN.format(total=106496, state=state, library=out / "library")
    more = api.run_job(api.loads_manifest(text), out=out / "run-elsewhere")  # a new out folder: only state_dir
    assert more["resumed_from"] == first["timesteps"] and more["timesteps"] >= 106496
    new_curve = read_learning_curve(state / "learning_curve.csv.gz")
    assert new_curve[: len(old_curve)] == old_curve and len(new_curve) > len(old_curve)
    assert new_curve[len(old_curve)]["timesteps"] == old_curve[-1]["timesteps"] + 16 * 64


@pytest.mark.slow
def test_imitation_primitive_plays_in_a_fresh_run_like_the_torch_policy_in_training(imitation_run):
    """The ONNX primitive under the `primitive` controller (phase clock, reference targets, the
    method's observation) traces the base path of the torch policy in its training environment."""
    import gaitstack
    from gaitstack_primitives.gait_library import find_primitive
    from gaitstack_primitives.train_job import model_from_state

    out, _ = imitation_run
    folder = out / "library" / "humanoid22-tiny"
    assert (folder / "reference.npz").is_file()
    prim = find_primitive(str(folder))
    assert prim.meta["transition_pose"] is None and prim.meta["discount"]["gamma"] == 0.99
    model = model_from_state(out / "state", n_envs=1)[0]
    env = LocomotionEnv(
        prim.env_params(
            init_noise=0.0,
            imitation={**prim.env_params().imitation.model_dump(), "reference_init": 0.0},
            commands={"mode": "fixed", "fixed": (0.8, 0.0, 0.0)},
        )
    )
    obs, _ = env.reset(seed=0)
    xs = []
    for _ in range(25):
        action, _ = model.predict(prim.normalize(obs), deterministic=True)
        obs, _, term, _, _ = env.step(action)
        xs.append(env.batch.qpos[0, :3].copy())
        if term:
            break
    text = f"""
name = "replay"
[robot]
name = "humanoid22"
[controller]
name = "primitive"
params = {{ name = "{folder}" }}
[task]
name = "track-velocity"
params = {{ duration = 0.5, stand_time = 0.0, command = [0.8, 0.0, 0.0] }}
[run]
physics_dt = 0.002
control_dt = 0.02
detect_falls = false
"""
    run = gaitstack.run(gaitstack.loads_manifest(text), write=False)
    walked = run.recording.base_pos[1 : len(xs) + 1]
    assert np.max(np.abs(walked - np.array(xs)[: len(walked)])) < 0.01
    phase = np.asarray(run.recording.extra["phase"])
    assert phase[0] > 0 and np.all(np.diff(phase[: len(phase) // 2]) > 0)  # the clock runs from 0


@pytest.mark.parametrize("name, sign", [("slope-up-15", 1.0), ("slope-down-15", -1.0)])
def test_slope_references_climb_at_the_grade_with_the_pelvis_height_over_the_ground(name, sign):
    """References derived by IK on a 15 deg incline (`gaitstack retarget --slope`): the pelvis climbs
    (or descends) at tan(15 deg) of the forward speed, and its height is read over the local ground."""
    ref = LocomotionBatch(_params(reference=name), 1).reference
    vz = float(ref.root_lin_vel[:, 2].mean())
    assert vz == pytest.approx(sign * np.tan(np.radians(15.0)) * ref.speed, rel=0.1)
    assert 0.75 < ref.root_height.min() and ref.root_height.max() < 1.0  # over the incline, not drifting with it
    assert ref.foot_contact.any(axis=0).all()  # each foot has stance phases


@pytest.mark.slow
def test_eval_of_an_imitation_primitive_reports_joint_error_flight_and_tracking(imitation_run, tmp_path):
    from gaitstack_primitives.primitive_eval import evaluate_manifest

    out, _ = imitation_run
    manifest = tmp_path / "eval.toml"
    manifest.write_text(f"""
name = "eval-humanoid-tiny"
[robot]
name = "humanoid22"
[controller]
name = "primitive"
params = {{ name = "{out / "library" / "humanoid22-tiny"}" }}
[task]
name = "track-velocity"
params = {{ duration = 2.0, stand_time = 0.0, command = [0.8, 0.0, 0.1] }}
[run]
physics_dt = 0.002
control_dt = 0.02
""")
    summary = evaluate_manifest(manifest, episodes=2, out=tmp_path / "eval")
    assert summary["episodes"] == 2
    assert 0.0 < summary["mean_joint_rms_to_reference_rad"] < 1.0
    assert 0.0 <= summary["mean_flight_share"] <= 1.0 and summary["mean_yaw_rate_error"] >= 0.0
    assert len(summary["fall_times_s"]) == summary["falls"] and all(0.0 < t <= 2.0 for t in summary["fall_times_s"])


def test_the_heading_frame_quaternion_keeps_the_tilt_and_drops_the_yaw():
    from gaitstack import quat_to_rpy
    from gaitstack_primitives.observation import remove_yaw

    rng = np.random.default_rng(0)
    rpy = np.column_stack([rng.uniform(-0.4, 0.4, 50), rng.uniform(-0.4, 0.4, 50), rng.uniform(-3.1, 3.1, 50)])
    cr, sr = np.cos(rpy[:, 0] / 2), np.sin(rpy[:, 0] / 2)
    cp, sp = np.cos(rpy[:, 1] / 2), np.sin(rpy[:, 1] / 2)
    cy, sy = np.cos(rpy[:, 2] / 2), np.sin(rpy[:, 2] / 2)
    quat = np.column_stack(  # ZYX: q = q_yaw q_pitch q_roll
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ]
    )
    out = remove_yaw(quat)
    assert np.allclose(np.linalg.norm(out, axis=1), 1.0)
    assert np.allclose(quat_to_rpy(out), np.column_stack([rpy[:, :2], np.zeros(50)]), atol=1e-9)


def _sole_heights(batch: LocomotionBatch) -> np.ndarray:
    """(K, f) sole-site heights over the floor along the batch's reference cycle."""
    r, ix = batch.reference, batch.ix
    return r._sole_heights(batch.model, r.q, r.root_height, r.root_quat, ix.joint_qpos, ix.base_qpos, ix.foot_sites)


def test_a_reference_curriculum_moves_from_one_derivation_of_a_clip_to_another():
    walk = LocomotionBatch(_params(), 1).reference
    low = LocomotionBatch(_params(reference="walk-crouched-10"), 1).reference
    blend = {"blend_from": "walk", "blend_start": 1000, "blend_samples": 4000}
    batch = LocomotionBatch(_params(reference="walk-crouched-10", imitation=blend), 1)
    assert batch.blend_weight == 0.0 and np.array_equal(batch.reference.q, walk.q)  # starts as blend_from
    curriculum = ReferenceCurriculum(batch.p.imitation, 0)
    assert [curriculum.advance(t) for t in (0, 1000, 3000, 5000, 9000)] == [0.0, 0.0, 0.5, 1.0, 1.0]
    gated = ReferenceCurriculum(batch.p.imitation.model_copy(update={"blend_gate": 0.25}), 0)
    gated.advance(3000)
    gated.judge(0.5)  # an evaluation with half its episodes fallen: the blend waits
    assert gated.advance(4000) == 0.5 and gated.state() == {"progress": 2000, "open": False, "weight": 0.5}
    gated.judge(0.25)
    assert gated.advance(4400) == pytest.approx(0.6)
    resumed = ReferenceCurriculum(batch.p.imitation, 4400, gated.state())
    assert resumed.advance(4800) == pytest.approx(0.7)  # a resumed run goes on from the saved progress
    batch.set_blend(0.5)
    mixed = (walk.root_height + low.root_height) / 2
    lifted = batch.reference.root_height - mixed  # the pelvis raised only where a sole would be under the floor
    assert lifted.min() >= -1e-12 and lifted.max() < 0.03
    assert np.allclose(_sole_heights(batch).min(axis=1)[lifted > 1e-9], 0.0, atol=1e-6)
    assert np.allclose(batch._q_mean, (walk.q.mean(axis=0) + low.q.mean(axis=0)) / 2)
    assert np.allclose(np.linalg.norm(batch.reference.root_quat, axis=1), 1.0)
    batch.set_blend(1.0)
    assert np.array_equal(batch.reference.q, low.q) and batch.blend_weight == 1.0
    assert walk.root_height.mean() - low.root_height.mean() == pytest.approx(0.10, abs=0.01)


def test_a_reference_curriculum_between_two_clips_mixes_by_phase_with_the_touchdowns_aligned():
    """Walk (1.27 s, 63 samples) -> jog (0.83 s, 42): the period, sample count and speed move from one to the
    other, the touch-downs stay at the walk's phases, a phase under way keeps its place in the cycle, and with
    blend_commands the drawn forward speeds follow the blended reference's."""
    jog_params = {"reference": "jog", "commands": {"mode": "uniform", "vx_range": (2.0, 2.8)}}
    walk = LocomotionBatch(_params(), 1).reference
    jog = LocomotionBatch(_params(**jog_params), 1).reference
    blend = {"blend_from": "walk", "blend_samples": 4000, "blend_commands": True}
    batch = LocomotionBatch(_params(imitation=blend, **jog_params), 64, seed=1)
    assert (walk.samples, jog.samples) == (63, 42)
    assert np.array_equal(batch.reference.q, walk.q) and np.allclose(batch.reference.qd, walk.qd)  # w = 0: the walk
    du = walk.phase_offset(jog)
    assert np.allclose(np.mod(walk.touchdown_phases() + du - jog.touchdown_phases() + 0.5, 1.0) - 0.5, 0, atol=0.02)
    batch.reset()
    assert batch.command[:, 0].min() >= 2.0 * walk.speed / jog.speed - 1e-9  # commands at the walk's pace
    assert batch.command[:, 0].max() <= 2.8 * walk.speed / jog.speed + 1e-9
    phase_fraction = batch.phase_s / batch.reference.period_s
    for w in (0.25, 0.5, 1.0):
        batch.set_blend(w)
        ref = batch.reference
        assert ref.period_s == pytest.approx((1 - w) * walk.period_s + w * jog.period_s)
        assert ref.samples == round(ref.period_s / walk.control_dt)
        assert ref.speed == pytest.approx((1 - w) * walk.speed + w * jog.speed)
        assert np.allclose(np.mod(ref.touchdown_phases() - walk.touchdown_phases() + 0.5, 1.0) - 0.5, 0, atol=0.04)
        assert np.allclose(batch.phase_s / ref.period_s, phase_fraction)
        if w < 1.0:  # mixed joints bend no clip's legs: raised out of the floor (the clip itself is as retargeted)
            assert _sole_heights(batch).min() > -1e-6
    # w = 1: the jog itself, its phase origin moved onto the walk's (a fractional shift: interpolated)
    shifted = np.roll(jog.q, -int(round(du * jog.samples)), axis=0)
    assert np.abs(batch.reference.q - shifted).max() < 0.1
    assert np.abs(batch.reference.q - jog.q).max() > 0.5  # the unshifted jog is not what is played
    batch.reset()
    assert 2.0 - 1e-9 <= batch.command[:, 0].min() and batch.command[:, 0].max() <= 2.8 + 1e-9


def test_a_state_saved_mid_curriculum_restores_the_phase_clocks_on_its_cycle():
    """Saved at blend 0.5 of walk -> jog and restored into a fresh batch (which starts at the walk's cycle), the
    episodes' phase clocks come back as saved when the blend is set back without rescaling (what a resumed training
    does); scaled from the walk's period they would shift."""
    params = _params(reference="jog", imitation={"blend_from": "walk", "blend_commands": True})
    batch = LocomotionBatch(params, 4, seed=2)
    batch.set_blend(0.5)
    batch.reset()
    for _ in range(7):
        batch.step(np.zeros((4, batch.action_dim)))
    saved = batch.get_state()
    fresh = LocomotionBatch(params, 4, seed=2)
    fresh.set_state(saved)
    fresh.set_blend(0.5, rescale_phase=False)
    assert np.array_equal(fresh.phase_s, batch.phase_s) and fresh.reference.period_s == batch.reference.period_s
    shifted = LocomotionBatch(params, 4, seed=2)
    shifted.set_state(saved)
    shifted.set_blend(0.5)
    assert not np.allclose(shifted.phase_s, batch.phase_s)


def _crouch_curriculum_manifest(tmp_path: Path, total: int, imitation: str) -> str:
    """The tiny imitation training on the crouched walk, with ``env.imitation = { <imitation> }`` and
    evaluations of 2 held-out episodes every 1024 samples."""
    text = IMITATION_TRAIN.format(total=total, state=tmp_path / "state", library=tmp_path / "library")
    text = text.replace('reference = "walk"\n', 'reference = "walk-crouched-10"\n')
    text = text.replace("[task.params.env.rewards]", f"imitation = {{ {imitation} }}\n[task.params.env.rewards]")
    return text.replace(
        "checkpoint_every = 8192", "checkpoint_every = 8192\nevaluation = { every = 1024, episodes = 2, seed = 7 }"
    )


@pytest.mark.slow
def test_a_reference_curriculum_keeps_the_library_to_the_full_reference(tmp_path):
    """The walk blended into the crouched walk over the first 2048 samples, evaluated every 1024: the
    evaluation at half the blend is logged but never kept; the library's policy comes from an evaluation
    at the full reference and its reference is the crouched walk's."""
    import json

    from gaitstack import api

    text = _crouch_curriculum_manifest(tmp_path, 5120, "blend_from = 'walk', blend_start = 0, blend_samples = 2048")
    metrics = api.run_job(api.loads_manifest(text), out=tmp_path / "run")
    assert metrics["selected"]["timesteps"] >= 2048
    meta = json.loads((tmp_path / "library/humanoid22-tiny/primitive.json").read_text())
    assert meta["reference"]["source"] == "walk-crouched-10"
    exported = np.load(tmp_path / "library/humanoid22-tiny/reference.npz")
    low = LocomotionBatch(_params(reference="walk-crouched-10"), 1).reference
    assert np.allclose(exported["root_height"], low.root_height)
    from gaitstack_primitives.learning_curve_csv import read_learning_curve

    curve = read_learning_curve(tmp_path / "state" / "learning_curve.csv.gz")
    evals = [r for r in curve if r.get("eval/return") not in (None, "")]
    blends = [r.get("eval/blend") for r in evals]
    assert blends[0] == pytest.approx(0.5) and not evals[0]["eval/best"]  # at 1024 samples: half the blend


@pytest.mark.slow
def test_a_gated_reference_curriculum_waits_for_the_policy(tmp_path):
    """blend_gate 0: the blend advances only while the last evaluation had no fall. The tiny policy falls
    in its first evaluation (at 1024 samples, the blend at half), and the blend stops there: no evaluation
    at the full reference, so no policy is selected for the library."""
    import json

    from gaitstack import api

    text = _crouch_curriculum_manifest(tmp_path, 4096, "blend_from = 'walk', blend_samples = 2048, blend_gate = 0.0")
    metrics = api.run_job(api.loads_manifest(text), out=tmp_path / "run")
    saved = json.loads((tmp_path / "state" / "state.json").read_text())["blend"]
    assert saved == {"progress": 1024, "open": False, "weight": 0.5}
    assert metrics["selected"] is None
    with pytest.raises(GaitstackError, match="blend_gate advances the reference curriculum"):  # at validation
        api.loads_manifest(text.replace("evaluation = {", "# evaluation = {"))


def test_a_primitive_takes_over_one_on_the_same_cycle_mid_stride():
    """A scheduler's switch between two imitation primitives of one clip (the library's humanoid22 walk and crouch):
    the phase clock and the previous actions carry on, and the reference moves from the walk's to the crouch's
    over handover_s instead of jumping (with handover_s = 0 it jumps)."""
    import gaitstack
    from gaitstack.sim.state_reader import StateReader
    from gaitstack_primitives.primitive_controller import PrimitiveController, PrimitiveParams

    manifest = gaitstack.loads_manifest(
        'name = "handover"\n[robot]\nname = "humanoid22"\n[controller]\nname = "primitive"\n'
        'params = { name = "humanoid22-walk" }\n[task]\nname = "stand"\n[run]\nphysics_dt = 0.004\ncontrol_dt = 0.02\n'
    )
    world = gaitstack.build(manifest).world
    state = StateReader(world).read(world.make_data())
    context = gaitstack.ControlContext(world.robot, world, 0.004, 0.02, 0)
    command = gaitstack.VelocityCommand(0.5, 0.0, 0.0)
    walk = PrimitiveController(PrimitiveParams(name="humanoid22-walk"))
    walk.reset(context, state)
    for _ in range(17):  # into the stride
        walk.compute(state, command)
    targets = {}
    for handover_s in (0.0, 1.0):
        crouch = PrimitiveController(PrimitiveParams(name="humanoid22-crouch", handover_s=handover_s))
        walk.obs.heading = 0.3  # as if the task had turned it: the commanded heading is the task's, carried over
        crouch.takeover(walk, context, state)
        assert crouch.obs.heading == 0.3 and not crouch.obs.first
        crouch.obs.heading = walk.obs.heading = 0.0  # the target comparison below: both from the robot's heading
        assert crouch.same_cycle(walk)
        assert crouch.phase_s == pytest.approx(walk.phase_s) and crouch.phase_s > 0.2
        assert np.array_equal(crouch.obs.a1, walk.obs.a1)
        targets[handover_s] = [crouch.compute(state, command).q for _ in range(60)]
        assert crouch._handover is None  # over after 1 s (50 ticks)
    jump, smooth = np.asarray(targets[0.0]), np.asarray(targets[1.0])
    knee = world.robot.joint_names.index("L_knee")
    # the same actions (same observations) on both: the targets differ by the reference blend only, all of it at the
    # first tick for the jump, almost none for the handover; equal once the handover is over
    walk_gap = np.abs(jump[0] - smooth[0])[knee]
    assert walk_gap > 0.05
    assert np.allclose(jump[-5:], smooth[-5:])
