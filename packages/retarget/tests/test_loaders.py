"""Each loader against a small file with known content; bad input is a clear error."""

from __future__ import annotations

import textwrap
from pathlib import Path

import gaitstack
import numpy as np
import pytest
from gaitstack.errors import GaitstackError
from gaitstack_retarget.asf_amc_loader import load_asf_amc
from gaitstack_retarget.bvh_loader import load_bvh
from gaitstack_retarget.deepmimic_loader import load_deepmimic
from gaitstack_retarget.motion_clip import MotionClip, Skeleton
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

SHARED = (gaitstack.data_dir() or Path("/nonexistent-GAITSTACK_DATA")) / "mocap" / "deepmimic"  # GAITSTACK_DATA

BVH = textwrap.dedent("""\
    HIERARCHY
    ROOT hips
    {
      OFFSET 0 0 0
      CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
      JOINT knee
      {
        OFFSET 0 -40 0
        CHANNELS 3 Zrotation Xrotation Yrotation
        End Site
        {
          OFFSET 0 -40 0
        }
      }
    }
    MOTION
    Frames: 2
    Frame Time: 0.05
    0 90 0 0 0 0 0 0 0
    10 90 0 0 0 0 90 0 0
    """)


def test_bvh_known_content(tmp_path):
    path = tmp_path / "leg.bvh"
    path.write_text(BVH)
    clip = load_bvh(path, units="cm")
    assert clip.fps == pytest.approx(20.0) and clip.n_frames == 2
    assert clip.skeleton.names == ("hips", "knee", "knee_end")
    k = clip.keypoints  # Z up: BVH y (up) -> z, BVH z -> -y
    assert np.allclose(k[0], [[0, 0, 0.9], [0, 0, 0.5], [0, 0, 0.1]], atol=1e-9)
    # frame 1: root moved 0.1 m along x; the knee bent 90 deg about BVH z (= -y in Z up): shank points +x
    assert np.allclose(k[1, 1], [0.1, 0, 0.5], atol=1e-9)
    assert np.allclose(k[1, 2], [0.1 + 0.4, 0, 0.5], atol=1e-9)


def test_bvh_channel_mismatch_names_the_line(tmp_path):
    path = tmp_path / "bad.bvh"
    path.write_text(BVH.replace("10 90 0 0 0 0 90 0 0", "10 90 0 0 0 0 90 0"))
    with pytest.raises(GaitstackError, match=r"bad.bvh:\d+: frame 1 has 8 values but the hierarchy declares 9"):
        load_bvh(path)


ASF = textwrap.dedent("""\
    :version 1.10
    :name test
    :units
      mass 1.0
      length 1.0
      angle deg
    :root
      order TX TY TZ RX RY RZ
      axis XYZ
      position 0 0 0
      orientation 0 0 0
    :bonedata
      begin
        id 1
        name femur
        direction 0 -1 0
        length 15.748031
        axis 0 0 0 XYZ
        dof rx ry rz
      end
      begin
        id 2
        name tibia
        direction 0 -1 0
        length 15.748031
        axis 0 0 0 XYZ
        dof rx
      end
    :hierarchy
      begin
        root femur
        femur tibia
      end
    """)
AMC = textwrap.dedent("""\
    :FULLY-SPECIFIED
    :DEGREES
    1
    root 0 31.496062 0 0 0 0
    femur 0 0 0
    tibia 0
    2
    root 0 31.496062 0 0 0 0
    femur 0 0 90
    tibia 0
    """)


def test_asf_amc_known_content(tmp_path):
    (tmp_path / "t.asf").write_text(ASF)
    (tmp_path / "t.amc").write_text(AMC)
    clip = load_asf_amc(tmp_path / "t.asf", tmp_path / "t.amc", fps=60)
    assert clip.skeleton.names == ("root", "femur", "tibia", "tibia_end")
    k = clip.keypoints  # 15.748 in = 0.4 m; root at 31.496 in = 0.8 m
    assert np.allclose(k[0, :, 2], [0.8, 0.8, 0.4, 0.0], atol=1e-6)
    # frame 2: femur rz = 90 deg (Acclaim z -> -y in Z up): the leg swings to point along +x
    assert np.allclose(k[1, 3], [0.8, 0.0, 0.8], atol=1e-6)


def test_amc_naming_an_unknown_bone(tmp_path):
    (tmp_path / "t.asf").write_text(ASF)
    (tmp_path / "t.amc").write_text(AMC.replace("tibia 0\n2", "fibula 0\n2"))
    with pytest.raises(
        GaitstackError, match=r"t.amc:\d+: AMC names bone 'fibula' that the ASF lacks.*Did you mean 'tibia'"
    ):
        load_asf_amc(tmp_path / "t.asf", tmp_path / "t.amc")


def test_nan_in_a_clip_is_named():
    skel = Skeleton(("root",), (-1,), np.zeros((1, 3)))
    pos = np.zeros((3, 3))
    pos[1, 2] = np.nan
    with pytest.raises(GaitstackError, match="root_pos holds NaN or inf .first at frame 1"):
        MotionClip(30.0, skel, pos, np.tile([1.0, 0, 0, 0], (3, 1)), np.tile([1.0, 0, 0, 0], (3, 1, 1)))


def test_deepmimic_walk(tmp_path):
    path = SHARED / "humanoid3d_walk.txt"
    if not path.is_file():
        pytest.skip(f"DeepMimic clips absent at {SHARED}")
    clip = load_deepmimic(path)
    assert clip.n_frames == 39 and clip.fps == pytest.approx(30.0, rel=1e-3)
    speed = (clip.root_pos[-1, 0] - clip.root_pos[0, 0]) / (clip.n_frames / clip.fps)
    assert 0.8 < speed < 1.1  # "about 1.0 m/s", forward along +x
    k = clip.keypoints
    right = clip.skeleton.names.index("right_ankle")
    assert (k[:, right, 1] < 0).mean() > 0.9  # the right foot is on the right (-y) in the Z-up frame
    assert k[:, :, 2].min() > 0.0 and clip.root_pos[:, 2].mean() > 0.8  # z up


DEEPMIMIC_LIKE = '{"Loop": "wrap", "Frames": [[0.05, 0, 0.9, 0, 1, 0, 0, 0], [0.05, 0.1, 0.9, 0, 1, 0, 0, 0]]}'


@pytest.mark.parametrize(
    "name, text",
    [
        ("zero_dt.bvh", BVH.replace("Frame Time: 0.05", "Frame Time: 0")),
        ("negative_dt.bvh", BVH.replace("Frame Time: 0.05", "Frame Time: -0.01")),
        ("one_frame.bvh", BVH.replace("Frames: 2", "Frames: 1").rsplit("10 90", 1)[0]),
        ("unbalanced.bvh", BVH.replace("}\nMOTION", "MOTION", 1)),
        ("nan.bvh", BVH.replace("10 90 0", "nan 90 0")),
        ("words.bvh", BVH.replace("10 90 0", "ten 90 0")),
        ("bad_offset.bvh", BVH.replace("OFFSET 0 -40 0", "OFFSET 0 x")),
        ("bad_channels.bvh", BVH.replace("CHANNELS 3 Zrotation", "CHANNELS three Zrotation")),
        ("toplevel_list.txt", "[1, 2, 3]"),
        ("unbalanced.txt", DEEPMIMIC_LIKE + "}"),
    ],
)
def test_malformed_clips_are_one_paragraph_errors(tmp_path, name, text):
    from gaitstack_retarget.clip_loading import load_clip

    path = tmp_path / name
    path.write_text(text)
    if name.endswith(".txt"):
        (tmp_path / "humanoid3d_character.txt").write_text("{}")
    with pytest.raises(GaitstackError) as err:
        load_clip(path)
    assert str(tmp_path) in err.value.message and "\n" not in err.value.message  # names the file (or its character)


def _mutate(data, raw: bytearray) -> bytes:
    """Up to six random byte flips, cuts and insertions."""
    for _ in range(data.draw(st.integers(1, 6))):
        op = data.draw(st.sampled_from(["flip", "cut", "insert"]))
        i = data.draw(st.integers(0, len(raw) - 1))
        if op == "flip":
            raw[i] = data.draw(st.integers(0, 255))
        elif op == "cut":
            del raw[i : i + data.draw(st.integers(1, 20))]
        else:
            raw[i:i] = data.draw(st.binary(min_size=1, max_size=8))
        if not raw:
            raw = bytearray(b"x")
    return bytes(raw)


def _loads_or_refuses(path: Path, **kwargs) -> None:
    from gaitstack_retarget.clip_loading import load_clip

    try:
        clip = load_clip(path, **kwargs)
    except GaitstackError as exc:
        assert "\n" not in exc.message
        return
    assert clip.n_frames >= 2 and clip.fps > 0 and np.all(np.isfinite(clip.root_pos))
    assert np.all(np.isfinite(clip.local_rot)) and np.all(np.isfinite(clip.root_rot))


FUZZ = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@FUZZ
@given(data=st.data())
def test_mutated_bvh_bytes_never_crash(tmp_path, data):
    """Random byte edits of a valid BVH: the loader returns a checked clip or a GaitstackError."""
    path = tmp_path / "mutated.bvh"
    path.write_bytes(_mutate(data, bytearray(BVH.encode())))
    _loads_or_refuses(path)


@FUZZ
@given(data=st.data())
def test_mutated_asf_and_amc_bytes_never_crash(tmp_path, data):
    """Random byte edits of a valid ASF or AMC: a checked clip or a GaitstackError."""
    asf, amc = bytearray(ASF.encode()), bytearray(AMC.encode())
    if data.draw(st.booleans()):
        asf = bytearray(_mutate(data, asf))
    else:
        amc = bytearray(_mutate(data, amc))
    (tmp_path / "t.asf").write_bytes(bytes(asf))
    (tmp_path / "t.amc").write_bytes(bytes(amc))
    _loads_or_refuses(tmp_path / "t.amc", skeleton=tmp_path / "t.asf")


CHARACTER = (
    '{"Skeleton": {"Joints": ['
    '{"ID": 0, "Name": "root", "Type": "none", "Parent": -1, "AttachX": 0, "AttachY": 0, "AttachZ": 0}, '
    '{"ID": 1, "Name": "knee", "Type": "spherical", "Parent": 0, "AttachX": 0, "AttachY": -0.4, "AttachZ": 0}]}}'
)
MOTION = '{\n"Loop": "wrap",\n"Frames":\n[\n[0.05, 0, 0.9, 0, 1, 0, 0, 0, 1, 0, 0, 0],\n[0.05, 0.1, 0.9, 0, 1, 0, 0, 0, 0.9, 0, 0, 0.1],\n[0, 0.2, 0.9, 0, 1, 0, 0, 0, 0.8, 0, 0, 0.2]\n]\n}\n'


@FUZZ
@given(data=st.data())
def test_mutated_deepmimic_bytes_never_crash(tmp_path, data):
    """Random byte edits of a DeepMimic motion or its character: a checked clip or a GaitstackError."""
    motion, character = bytearray(MOTION.encode()), bytearray(CHARACTER.encode())
    if data.draw(st.booleans()):
        motion = bytearray(_mutate(data, motion))
    else:
        character = bytearray(_mutate(data, character))
    (tmp_path / "walk.txt").write_bytes(bytes(motion))
    (tmp_path / "character.txt").write_bytes(bytes(character))
    _loads_or_refuses(tmp_path / "walk.txt", skeleton=tmp_path / "character.txt")


@pytest.mark.parametrize("encoding", ["latin-1", "utf-16", "utf-8-sig"])
def test_asf_amc_in_legacy_encodings_and_windows_line_ends(tmp_path, encoding):
    """HDM05-style files: a Latin-1 header comment (or UTF-16 / a BOM), CRLF line ends, no final newline."""
    header = "# Aufnahme: Gehen, Schrittlänge normal\n"
    (tmp_path / "t.asf").write_bytes((header + ASF).replace("\n", "\r\n").encode(encoding))
    (tmp_path / "t.amc").write_bytes((header + AMC).rstrip("\n").replace("\n", "\r\n").encode(encoding))
    clip = load_asf_amc(tmp_path / "t.asf", tmp_path / "t.amc", fps=60)
    assert clip.n_frames == 2 and clip.skeleton.names == ("root", "femur", "tibia", "tibia_end")
