"""Round trips, Pinocchio against MuJoCo, the pipeline's figures on the real clips, the reference file."""

from __future__ import annotations

from pathlib import Path

import gaitstack
import mujoco
import numpy as np
import pytest
from gaitstack.errors import GaitstackError
from gaitstack.robot import RobotDescription
from gaitstack_retarget.canonical_pose import segment_rotations
from gaitstack_retarget.joint_mapping import JointMapping, map_joints
from gaitstack_retarget.keypoint_ik import KeypointIK
from gaitstack_retarget.motion_clip import MotionClip, Skeleton, rotation_to_wxyz
from gaitstack_retarget.preprocessing import clip_channels, detect_outliers, inject_spikes
from gaitstack_retarget.reference_file import load_reference, save_reference
from gaitstack_retarget.rest_pose import repose, t_pose_turns
from gaitstack_retarget.retarget_pipeline import retarget
from gaitstack_retarget.robot_kinematics import RobotKinematics
from gaitstack_retarget.role_mapping import mapping_from_roles
from gaitstack_retarget.skeleton_roles import recognise
from gaitstack_robots import robot_folder
from scipy.spatial.transform import Rotation

SHARED = (gaitstack.data_dir() or Path("/nonexistent-GAITSTACK_DATA")) / "mocap" / "deepmimic"  # GAITSTACK_DATA
ROBOT = RobotDescription.from_folder(robot_folder("humanoid22"))
DM_NAMES = (
    "root",
    "chest",
    "neck",
    "right_hip",
    "right_knee",
    "right_ankle",
    "right_shoulder",
    "right_elbow",
    "right_wrist",
    "left_hip",
    "left_knee",
    "left_ankle",
    "left_shoulder",
    "left_elbow",
    "left_wrist",
)
DM_PARENTS = (-1, 0, 1, 0, 3, 4, 1, 6, 7, 0, 9, 10, 1, 12, 13)


def dm_like_skeleton() -> Skeleton:
    off = {
        "chest": (0, 0, 0.236),
        "neck": (0, 0, 0.224),
        "right_hip": (0, -0.085, 0),
        "right_knee": (0, 0, -0.4215),
        "right_ankle": (0, 0, -0.4099),
        "right_shoulder": (-0.024, -0.183, 0.2435),
        "right_elbow": (0, 0, -0.275),
        "right_wrist": (0, 0, -0.259),
    }
    offsets = []
    for n in DM_NAMES:
        key = n.replace("left", "right")
        x, y, z = off.get(key, (0, 0, 0))
        offsets.append((x, -y if n.startswith("left") else y, z))
    return Skeleton(DM_NAMES, DM_PARENTS, np.array(offsets, dtype=float))


MAPPING = mapping_from_roles(recognise(dm_like_skeleton()), ROBOT)  # the robot's segment mapping


def robot_motion(t: int = 40, seed: int = 0) -> np.ndarray:
    """A smooth joint trajectory (t, 22) inside the limits."""
    kin = RobotKinematics(ROBOT)
    lo, hi = kin.limits[:, 0], kin.limits[:, 1]
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0, 2 * np.pi, ROBOT.n_joints)
    s = np.sin(np.linspace(0, 2 * np.pi, t)[:, None] + phase)
    return lo + (hi - lo) * (0.5 + 0.35 * s)


def test_joint_map_round_trip_from_the_robots_own_motion():
    """Source rotations composed from the robot's joint angles through the mapping give them back.

    Euler angles are unique only with the middle angle in (-pi/2, pi/2): the joints mapped to a middle
    axis (hip roll, shoulder roll, ...) are kept there; beyond it the mapping picks the other solution."""
    q = robot_motion()
    for name, e in MAPPING.spec.joints.items():
        if e.order[1] == e.axis:
            col = ROBOT.joint_names.index(name)
            q[:, col] = np.clip(q[:, col], -1.4, 1.4)
    t = len(q)
    local = np.tile([1.0, 0, 0, 0], (t, len(DM_NAMES), 1))
    for source in {e.source for e in MAPPING.spec.joints.values()}:
        entries = {n: e for n, e in MAPPING.spec.joints.items() if e.source == source}
        order = next(iter(entries.values())).order
        angles = np.zeros((t, 3))
        for name, e in entries.items():
            angles[:, order.index(e.axis)] = (q[:, ROBOT.joint_names.index(name)] - e.offset) / e.scale
        local[:, DM_NAMES.index(source)] = rotation_to_wxyz(Rotation.from_euler(order, angles), (t,))
    clip = MotionClip(30.0, dm_like_skeleton(), np.tile([0, 0, 0.95], (t, 1)), np.tile([1.0, 0, 0, 0], (t, 1)), local)
    segments = segment_rotations(clip, recognise(clip.skeleton))[1]
    back, clipped = map_joints(clip, MAPPING, ROBOT, RobotKinematics(ROBOT).limits, segments)
    assert clipped == 0.0
    assert np.allclose(back, q, atol=1e-9)
    # the same motion on a T-pose rest, facing +y: the segment rotations remove both
    turned = repose(clip, {"root": Rotation.from_euler("z", 90, degrees=True)})
    t_pose = repose(turned, t_pose_turns(turned, ("left_shoulder", "right_shoulder")))
    assert np.abs(t_pose.keypoints - clip.keypoints).max() < 1e-12
    assert not np.allclose(t_pose.local_rot, clip.local_rot)
    again, _ = map_joints(
        t_pose, MAPPING, ROBOT, RobotKinematics(ROBOT).limits, segment_rotations(t_pose, recognise(t_pose.skeleton))[1]
    )
    assert np.allclose(again, q, atol=1e-9)


def test_ik_reaches_the_robots_own_keypoints():
    kin = RobotKinematics(ROBOT)
    names = list(MAPPING.spec.keypoints)
    ik = KeypointIK(kin, names, MAPPING.spec.scale.feet, names[0])
    rng = np.random.default_rng(1)
    for joints in robot_motion(t=8, seed=3):
        q_true = kin.configuration(np.array([0.1, -0.2, 0.9]), np.array([1.0, 0, 0, 0]), joints)
        targets = kin.frame_positions(q_true, [kin.frame_id(n) for n in names])
        seed = kin.configuration(
            np.array([0.1, -0.2, 0.9]),
            np.array([1.0, 0, 0, 0]),
            np.clip(joints + rng.normal(0, 0.1, joints.shape), kin.limits[:, 0], kin.limits[:, 1]),
        )
        q, _ = ik.solve(seed, targets, np.eye(3))
        reached = kin.frame_positions(q, [kin.frame_id(n) for n in names])
        assert np.abs(reached - targets).max() < 2e-3
        assert (q[kin.q_index] >= kin.limits[:, 0] - 1e-12).all() and (q[kin.q_index] <= kin.limits[:, 1] + 1e-12).all()


def test_ik_keeps_the_foot_boxes_above_the_floor():
    """A seed with the left foot raised and pitched toe-down, its ankle target where it is: the toe
    goes 2+ cm into the floor the right foot stands on without a floor; with the floor the IK rotates the foot up instead of
    missing the ankle target (within 2 mm of the floor, the keypoints still met)."""
    from gaitstack_retarget.keypoint_ik import Floor
    from gaitstack_retarget.sole_corners import sole_corners

    kin = RobotKinematics(ROBOT)
    names = list(MAPPING.spec.keypoints)
    ik = KeypointIK(kin, names, MAPPING.spec.scale.feet, names[0])
    joints = np.zeros(ROBOT.n_joints)
    joints[ROBOT.joint_names.index("L_hip_pitch")] = -0.4
    joints[ROBOT.joint_names.index("L_knee")] = 0.4
    joints[ROBOT.joint_names.index("L_ankle_pitch")] = 0.5  # toe down
    seed = kin.configuration(np.array([0.0, 0.0, 0.9]), np.array([1.0, 0, 0, 0]), joints)
    targets = kin.frame_positions(seed, [kin.frame_id(n) for n in names])
    corners = sole_corners(ROBOT, ["L_foot", "R_foot"])
    points = [(kin.frame_id(f), c[c[:, 2] == c[:, 2].min()]) for f, c in corners.items()]
    floor_z = float(kin.trajectory_points(seed[None], points)[0, 1, :, 2].min())  # the right foot stands on it
    floor = Floor(floor_z, 0.0, 0.0, tuple(points))
    free, _ = ik.solve(seed, targets, np.eye(3))
    held, _ = ik.solve(seed, targets, np.eye(3), floor=floor)
    assert kin.trajectory_points(free[None], points)[0, 0, :, 2].min() < floor_z - 0.02
    assert kin.trajectory_points(held[None], points)[0, :, :, 2].min() > floor_z - 0.002
    reached = kin.frame_positions(held, [kin.frame_id(n) for n in names])
    assert np.abs(reached - targets).max() < 3e-3


def test_pinocchio_and_mujoco_agree_on_the_keypoints():
    kin = RobotKinematics(ROBOT)
    model = mujoco.MjModel.from_xml_path(str(ROBOT.mjcf_path))
    data = mujoco.MjData(model)
    adr = [model.jnt_qposadr[model.joint(j).id] for j in ROBOT.joint_names]
    for joints in robot_motion(t=10, seed=5):
        quat = Rotation.random(random_state=int(joints[0] * 1e6) % 1000).as_quat()
        wxyz = np.array([quat[3], *quat[:3]])
        q = kin.configuration(np.array([0.3, 0.1, 1.0]), wxyz, joints)
        data.qpos[:3], data.qpos[3:7] = [0.3, 0.1, 1.0], wxyz
        data.qpos[adr] = joints
        mujoco.mj_kinematics(model, data)
        for frame in ("L_hand", "R_hand", "L_foot", "R_foot", "head"):
            assert np.allclose(kin.frame_positions(q, [kin.frame_id(frame)])[0], data.site(frame).xpos, atol=1e-9)
        for body in ("pelvis", "L_ankle_pitch_link", "R_ankle_pitch_link"):
            assert np.allclose(kin.frame_positions(q, [kin.frame_id(body)])[0], data.body(body).xpos, atol=1e-9)


MAPPING_TEXT = """source_skeleton = "deepmimic-humanoid3d"
[joints]
L_knee = { source = "left_knee", order = "YXZ", axis = "Y" }
[keypoints]
pelvis = "root"
[groups]
pelvis = ["pelvis"]
[scale]
source_leg = ["left_hip", "left_knee", "left_ankle"]
robot_leg = 0.82
ankle_height = 0.07
soles = ["L_foot", "R_foot"]
feet = ["L_ankle_pitch_link", "R_ankle_pitch_link"]
head = "head"
"""


def test_mapping_naming_a_joint_the_robot_lacks(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(MAPPING_TEXT.replace("L_knee = {", "L_kneee = {"))
    with pytest.raises(GaitstackError, match=r"bad.toml: joints.*lacks: \['L_kneee'\].*Did you mean 'L_knee'"):
        JointMapping.from_file(bad, ROBOT)


def test_outlier_rules_on_a_generated_clip():
    t = 120
    phase = np.linspace(0, 4 * np.pi, t)
    local = np.tile([1.0, 0, 0, 0], (t, len(DM_NAMES), 1))
    for j in range(1, len(DM_NAMES)):
        local[:, j] = rotation_to_wxyz(
            Rotation.from_rotvec(np.stack([0.6 * np.sin(phase + j), 0.3 * np.cos(phase), 0 * phase], 1)), (t,)
        )
    clip = MotionClip(30.0, dm_like_skeleton(), np.tile([0, 0, 0.9], (t, 1)), np.tile([1.0, 0, 0, 0], (t, 1)), local)
    spiked, mask = inject_spikes(clip, np.random.default_rng(0), count=10, magnitude=0.6)
    flags = detect_outliers(clip_channels(spiked), "deviation")
    assert (flags & mask).sum() / mask.sum() >= 0.9 and (flags & ~mask).sum() <= 3
    values = detect_outliers(clip_channels(spiked), "values")
    assert (values & mask).sum() < (flags & mask).sum()  # the plain rule misses spikes inside the range


def real_clip(name: str):
    path = SHARED / f"humanoid3d_{name}.txt"
    if not path.is_file():
        pytest.skip(f"DeepMimic clips absent at {SHARED}")
    from gaitstack_retarget.deepmimic_loader import load_deepmimic

    return load_deepmimic(path)


@pytest.mark.slow
def test_ik_targets_on_walk_with_foot_lock():
    m = retarget(real_clip("walk"), ROBOT, "ik").metrics
    assert m["joint_limit_violations"] == 0
    assert m["rms_keypoint_error_m"]["feet"] <= 0.01
    assert m["rms_keypoint_error_m"]["hands"] <= 0.02
    assert m["rms_keypoint_error_m"]["pelvis"] <= 0.005
    assert (
        m["ik_iterations_mean"] <= 20
    )  # converges well inside the 30-iteration cap; time: tools/bench/bench_retarget.py
    assert m["floor_shift_m"] <= 0.005  # no foot-box corner left under the floor by more than 5 mm
    locked = retarget(real_clip("walk"), ROBOT, "ik", foot_lock=True).metrics
    assert locked["stance_sliding_m_per_s"] <= 0.10 and locked["stance_hovering_m"] <= 0.005


@pytest.mark.slow
def test_crouched_walk_keeps_the_head_low():
    m = retarget(real_clip("stealthy_walk"), ROBOT, "ik").metrics
    assert m["max_head_height_m"] < 1.6


@pytest.mark.slow
def test_a_crouched_walk_derived_from_the_walk():
    """crouch_depth 0.10: the walk's pelvis and head 0.10 m lower (within 1 cm), the feet still met
    (the knees and hips bend; the ankle reaches its dorsiflexion limit, not past it)."""
    walk = retarget(real_clip("walk"), ROBOT, "ik", foot_lock=True)
    low = retarget(real_clip("walk"), ROBOT, "ik", foot_lock=True, crouch_depth=0.10)
    assert walk.metrics["max_head_height_m"] - low.metrics["max_head_height_m"] == pytest.approx(0.10, abs=0.01)
    assert walk.root_pos[:, 2].mean() - low.root_pos[:, 2].mean() == pytest.approx(0.10, abs=0.01)
    assert low.metrics["joint_limit_violations"] == 0 and low.metrics["rms_keypoint_error_m"]["feet"] <= 0.01
    knee = ROBOT.joint_names.index("L_knee")
    assert low.q[:, knee].min() > walk.q[:, knee].min() + 0.3
    with pytest.raises(gaitstack.GaitstackError, match="a crouched reference needs the ik method"):
        retarget(real_clip("walk"), ROBOT, "joint-map", crouch_depth=0.10)


def test_reference_round_trip_and_validation(tmp_path):
    t = 30
    q = robot_motion(t=t)
    from gaitstack_retarget.retarget_pipeline import RetargetResult

    result = RetargetResult(
        "ik",
        30.0,
        ROBOT.joint_names,
        np.tile([0, 0, 0.95], (t, 1)),
        np.tile([1.0, 0, 0, 0], (t, 1)),
        q,
        np.zeros((t, 2), bool),
        ("pelvis",),
        np.zeros((t, 1, 3)),
        np.zeros((t, 1, 3)),
        {"joint_limit_violations": 0},
    )
    path = save_reference(result, "humanoid22", tmp_path / "ref.npz")
    ref = load_reference(path)
    assert ref.joint_names == ROBOT.joint_names and np.allclose(ref.q, q) and ref.metrics["joint_limit_violations"] == 0
    assert np.allclose(ref.qd[1:-1], (q[2:] - q[:-2]) * 15.0)
    data = dict(np.load(path, allow_pickle=False))
    data["root_quat"] = data["root_quat"] * 2
    np.savez(tmp_path / "bad.npz", **data)
    with pytest.raises(GaitstackError, match="unit quaternions"):
        load_reference(tmp_path / "bad.npz")
    # the built-in joint-replay controller plays it
    from gaitstack import api

    text = f"""name = "replay"
[robot]
name = "humanoid22"
[controller]
name = "joint-replay"
params = {{ file = "{path}" }}
[task]
name = "stand"
params = {{ duration = 0.5 }}
[run]
detect_falls = false
"""
    rec = api.run(api.loads_manifest(text), write=False).recording
    col = ROBOT.joint_names.index("L_knee")
    assert np.allclose(rec.q_ref[0, col], q[0, col])


def test_the_floor_is_not_moved_by_a_dropped_frame():
    """One frame of the walk with the whole body 10 cm too low (a dropped frame): the floor comes
    from the stance ankles, not that frame's, and the IK holds that frame's feet toward the floor,
    so the other frames sit within 2.5 cm of where they sit on the clean clip (the minimum would
    have lifted them 10 cm; what is left is the one frame's compromise, which the ground alignment
    still keeps above the floor)."""
    import dataclasses

    from gaitstack_retarget.retarget_pipeline import robust_floor

    clip = real_clip("walk")
    root = clip.root_pos.copy()
    root[20, 2] -= 0.10
    dropped = dataclasses.replace(clip, root_pos=root)
    clean = retarget(clip, ROBOT, "ik", foot_lock=True)
    bad = retarget(dropped, ROBOT, "ik", foot_lock=True)
    others = [t for t in range(clip.n_frames) if abs(t - 20) > 2]
    assert np.abs(bad.root_pos[others, 2] - clean.root_pos[others, 2]).max() < 0.025
    z = np.array([[0.05, 0.12], [0.051, 0.2], [0.052, 0.3], [0.05, 0.25]] * 5 + [[-0.05, 0.1]])
    assert robust_floor(z) == 0.05  # the -0.05 frame is an outlier
    assert robust_floor(z[z > 0]) == 0.05 and robust_floor(np.array([0.05, 0.049, 0.06])) == 0.049
