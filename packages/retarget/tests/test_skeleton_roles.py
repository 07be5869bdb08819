"""Skeleton recognition by joint names, the unrecognised-skeleton error, and retargeting a skeleton
known only by its roles (the DeepMimic clips under other naming conventions)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import gaitstack
import numpy as np
import pytest
from gaitstack.errors import GaitstackError
from gaitstack.robot import RobotDescription
from gaitstack_retarget.motion_clip import Skeleton
from gaitstack_retarget.skeleton_roles import KNOWN_SKELETONS, REQUIRED_ROLES, normalise, recognise, renaming
from gaitstack_robots import robot_folder

ROBOT = RobotDescription.from_folder(robot_folder("humanoid22"))
SHARED = (gaitstack.data_dir() or Path("/nonexistent-GAITSTACK_DATA")) / "mocap" / "deepmimic"  # GAITSTACK_DATA


def skeleton_of(names: list[str]) -> Skeleton:
    return Skeleton(tuple(names), (-1,) + (0,) * (len(names) - 1), np.zeros((len(names), 3)))


@pytest.mark.parametrize("name", list(KNOWN_SKELETONS))
def test_every_known_skeleton_is_recognised_with_its_extra_joints_and_spelling(name):
    table = KNOWN_SKELETONS[name]
    # namespaced, spelt with other separators, and with joints the table does not name
    spelt = [f"rig:{j.replace('_', ' ')}" if i % 2 else j for i, j in enumerate(table.values())]
    got = recognise(skeleton_of(["Spine1", *spelt, "LeftHandThumb1", "end_site"]))
    assert got.name == name
    assert {r: normalise(j) for r, j in got.roles.items()} == {r: normalise(j) for r, j in table.items()}


def test_deepmimic_names_are_not_taken_for_smplx():
    # the DeepMimic joint names are SMPL-X's but for the root, which decides
    got = recognise(skeleton_of(list(KNOWN_SKELETONS["deepmimic-humanoid3d"].values())))
    assert got.name == "deepmimic-humanoid3d"


def test_an_unknown_skeleton_names_the_roles_it_could_not_fill_and_how_to_map_it():
    names = [j for r, j in KNOWN_SKELETONS["humanik"].items() if r not in ("left_elbow", "right_elbow")]
    with pytest.raises(GaitstackError) as err:
        recognise(skeleton_of(["Bone1", *names]), where="clip.bvh")
    text = str(err.value)
    assert "humanik" in text and "left_elbow (expected 'LeftForeArm')" in text and "right_elbow" in text
    assert "--mapping" in text and "clip.bvh" in text
    assert set(REQUIRED_ROLES) >= {"left_elbow", "right_elbow"}


def renamed(clip, names: dict[str, str], prefix: str = ""):
    sk = clip.skeleton
    return dataclasses.replace(
        clip, skeleton=Skeleton(tuple(prefix + names.get(n, n) for n in sk.names), sk.parents, sk.offsets)
    )


HUMANIK = renaming("deepmimic-humanoid3d", "humanik")  # the DeepMimic joints under HumanIK names


def test_the_walk_under_mixamo_names_retargets_like_the_deepmimic_path():
    """The same clip, its joints renamed as Mixamo's: recognised as HumanIK and retargeted through
    the same segment mapping (roles.toml), so the result is the DeepMimic path's (the issue asks
    1 cm; the computation is the same, so it agrees to round-off), its heading within 2 degrees."""
    from gaitstack_retarget.retarget_pipeline import retarget

    clip = deepmimic_walk()
    direct = retarget(clip, ROBOT, "ik", foot_lock=True)
    by_roles = retarget(renamed(clip, MIXAMO_NAMES), ROBOT, "ik", foot_lock=True)
    assert direct.metrics["source_skeleton"] == "deepmimic-humanoid3d"
    assert by_roles.metrics["source_skeleton"] == "humanik"
    common = [by_roles.keypoint_names.index(n) for n in direct.keypoint_names]
    assert np.abs(direct.robot_keypoints - by_roles.robot_keypoints[:, common]).max() < 1e-6
    m = by_roles.metrics
    assert m["joint_limit_violations"] == 0 and m["pelvis_heading_error_deg"] < 2.0
    assert m["rms_keypoint_error_m"]["feet"] <= 0.01 and m["rms_keypoint_error_m"]["hands"] <= 0.02
    assert m["floor_shift_m"] <= 0.005 and m["stance_hovering_m"] <= 0.005


def test_joint_map_needs_the_robots_segment_mapping(tmp_path):
    """A robot whose roles file has no [joints] retargets recognised skeletons by IK only: the
    joint-map method is refused, naming the file and the way out."""
    import shutil

    from gaitstack_retarget.role_mapping import choose_mapping

    folder = tmp_path / "humanoid22"
    shutil.copytree(robot_folder("humanoid22"), folder)
    roles = folder / "retarget" / "roles.toml"
    text = roles.read_text()
    roles.write_text(text[: text.index("[joints]")] + text[text.index("[keypoints]") :])
    robot = RobotDescription.from_folder(folder)
    skeleton = skeleton_of(list(KNOWN_SKELETONS["humanik"].values()))
    with pytest.raises(
        GaitstackError, match=r"joint-space mapping for the 'humanik' skeleton.*no \[joints\].*--method ik"
    ):
        choose_mapping(skeleton, robot, "joint-map", None)
    mapping, recognised = choose_mapping(skeleton, robot, "ik", None)
    assert not mapping.spec.joints and recognised.name == "humanik"
    assert choose_mapping(skeleton, ROBOT, "joint-map", None)[0].spec.sources == "segments"


def deepmimic_walk():
    from gaitstack_retarget.deepmimic_loader import load_deepmimic

    path = SHARED / "humanoid3d_walk.txt"
    if not path.is_file():
        pytest.skip(f"DeepMimic clips absent at {SHARED}")
    return load_deepmimic(path)


MIXAMO_NAMES = renaming("deepmimic-humanoid3d", "humanik", prefix="mixamorig:")
CONVENTIONS = {  # exporter-like variants of one clip: names, rotation order, units, up axis, encoding
    "mixamo-cm-y-zxy-latin1": dict(names=MIXAMO_NAMES, order="ZXY", units="cm", up_axis="y", encoding="latin-1"),
    "humanik-m-z-xyz": dict(names=HUMANIK, order="XYZ", units="m", up_axis="z", encoding="utf-8"),
    "humanik-inch-y-yxz": dict(names=HUMANIK, order="YXZ", units="inch", up_axis="y", encoding="utf-8"),
    "deepmimic-mm-y-zyx": dict(names={}, order="ZYX", units="mm", up_axis="y", encoding="utf-8"),
}


@pytest.mark.parametrize("convention", list(CONVENTIONS))
def test_bvh_exports_in_other_conventions_load_back_to_the_same_motion(convention, tmp_path):
    """The walk written as BVH under other joint names, rotation orders, units and up axes (one with
    a Latin-1 header comment and Windows line ends): the loader finds the units and the up axis
    from the rest pose, and the joints land where the original's are (within 0.1 mm)."""
    from gaitstack_retarget.bvh_writer import write_bvh
    from gaitstack_retarget.clip_loading import load_clip

    clip = deepmimic_walk()
    kw = CONVENTIONS[convention]
    path = write_bvh(clip, tmp_path / "walk.bvh", header_comment="# Exportiert für gaitstack", **kw)
    if kw["encoding"] == "latin-1":
        path.write_bytes(path.read_bytes().replace(b"\n", b"\r\n"))
    back = load_clip(path)
    order = [back.skeleton.names.index(kw["names"].get(n, n)) for n in clip.skeleton.names]  # written depth-first
    assert len(back.skeleton.names) == len(clip.skeleton.names)
    assert back.fps == pytest.approx(clip.fps)
    assert np.abs(back.keypoints[:, order] - clip.keypoints).max() < 1e-4


ACCLAIM_NAMES = renaming("deepmimic-humanoid3d", "acclaim-cmu")
EXPORTS = {  # exporter-like files of one clip, with the rest poses and axes of other tools
    "bvh-mixamo-t-pose-cm-y-up": dict(format="bvh", rest="t", names=MIXAMO_NAMES, order="ZXY", units="cm", up_axis="y"),
    "bvh-humanik-a-pose-facing-y-m-z-up": dict(
        format="bvh", rest="a", facing=90.0, names=HUMANIK, order="XYZ", units="m", up_axis="z"
    ),
    "asf-amc-cmu-bone-axes-t-pose-latin1": dict(format="asf", rest="t", names=ACCLAIM_NAMES),
    "asf-amc-cmu-own-rest": dict(format="asf", rest=None, names=ACCLAIM_NAMES),
}


def export(clip, tmp_path, kw):
    """``clip`` written in the export's convention and loaded back."""
    from gaitstack_retarget.asf_amc_loader import load_asf_amc
    from gaitstack_retarget.asf_amc_writer import write_asf_amc
    from gaitstack_retarget.bvh_writer import write_bvh
    from gaitstack_retarget.clip_loading import load_clip
    from gaitstack_retarget.rest_pose import repose, t_pose_turns
    from scipy.spatial.transform import Rotation

    if kw.get("facing"):
        clip = repose(clip, {"root": Rotation.from_euler("z", kw["facing"], degrees=True)})
    if kw["rest"]:
        clip = repose(
            clip, t_pose_turns(clip, ("left_shoulder", "right_shoulder"), 90.0 if kw["rest"] == "t" else 45.0)
        )
    if kw["format"] == "bvh":
        options = {k: kw[k] for k in ("names", "order", "units", "up_axis")}
        return load_clip(write_bvh(clip, tmp_path / "clip.bvh", **options))
    rng = np.random.default_rng(0)
    axes = {bone: tuple(rng.uniform(-40, 40, 3)) for bone in kw["names"].values()}
    asf, amc = write_asf_amc(
        clip,
        tmp_path / "clip.asf",
        tmp_path / "clip.amc",
        names=kw["names"],
        axes=axes,
        header_comment="Exportiert für gaitstack",
        encoding="latin-1",
    )
    amc.write_bytes(amc.read_bytes().replace(b"\n", b"\r\n"))
    assert load_clip(amc).fps == 120.0  # an AMC file has no frame rate: CMU's and HDM05's by default
    back = load_clip(amc, amc_fps=clip.fps)  # the ASF found beside it
    assert back.skeleton.names == load_asf_amc(asf, amc).skeleton.names and back.fps == clip.fps
    return back


@pytest.mark.parametrize("name", list(EXPORTS))
def test_exports_with_other_rest_poses_and_axes_retarget_like_the_deepmimic_clip(name, tmp_path):
    """The walk exported with a T- or A-pose rest, a rest facing +y, bone axis frames (ASF), other
    names, units and up axes: recognised, its segments measured from the canonical pose, so both
    methods give the DeepMimic path's motion (the issue asks 1 cm on the keypoints; the files hold
    6 decimals, so within 10 um)."""
    from gaitstack_retarget.retarget_pipeline import retarget

    clip = deepmimic_walk()
    kw = EXPORTS[name]
    back = export(clip, tmp_path, kw)
    assert back.skeleton.names != clip.skeleton.names
    for method in ("ik", "joint-map"):
        direct = retarget(clip, ROBOT, method, foot_lock=method == "ik")
        exported = retarget(back, ROBOT, method, foot_lock=method == "ik")
        assert exported.metrics["source_skeleton"] == ("humanik" if kw["format"] == "bvh" else "acclaim-cmu")
        common = [exported.keypoint_names.index(n) for n in direct.keypoint_names]
        assert np.abs(direct.robot_keypoints - exported.robot_keypoints[:, common]).max() < 1e-5
        assert np.abs(direct.q - exported.q).max() < 1e-4
        assert exported.metrics["pelvis_heading_error_deg"] < 2.0
    rest = exported.metrics["source_rest_pose"]  # what the canonical pose corrected, as the CLI prints it
    assert rest["facing_deg"] == pytest.approx(kw.get("facing", 0.0), abs=0.5)
    arms = {"t": 90.0, "a": 45.0, None: None}[kw["rest"]]
    assert rest["segment_swing_deg"].get("left_shoulder") == (pytest.approx(arms, abs=0.5) if arms else None)


def test_an_export_at_another_frame_rate_retargets_like_the_deepmimic_clip(tmp_path):
    """The walk resampled to 60 frames/s and written as a HumanIK BVH: every other frame of its
    retargeted motion is the 30 frames/s DeepMimic path's, within the issue's 1 cm (measured 0.3 mm:
    the stance detection and the IK's warm starts see twice the frames)."""
    from gaitstack_retarget.bvh_writer import write_bvh
    from gaitstack_retarget.clip_loading import load_clip
    from gaitstack_retarget.retarget_pipeline import retarget

    clip = deepmimic_walk()
    back = load_clip(write_bvh(clip.resample(60.0), tmp_path / "walk60.bvh", names=HUMANIK))
    assert back.fps == pytest.approx(60.0, rel=1e-5)
    for method in ("ik", "joint-map"):
        direct = retarget(clip, ROBOT, method, foot_lock=method == "ik")
        fast = retarget(back, ROBOT, method, foot_lock=method == "ik")
        common = [fast.keypoint_names.index(n) for n in direct.keypoint_names]
        every_other = fast.robot_keypoints[::2][:, common]
        assert np.abs(direct.robot_keypoints[: len(every_other)] - every_other).max() < 0.002


def test_resampling_keeps_the_motion_and_its_span():
    clip = deepmimic_walk()
    at_60 = clip.resample(2 * clip.fps)
    assert at_60.n_frames == 2 * (clip.n_frames - 1) + 1
    assert np.abs(at_60.keypoints[::2] - clip.keypoints).max() < 1e-9  # the original frames stay
    between = 0.5 * (clip.keypoints[:-1] + clip.keypoints[1:])
    assert np.abs(at_60.keypoints[1::2] - between).max() < 0.01  # in between: near the chord
