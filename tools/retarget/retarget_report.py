"""The issue's tables: the four DeepMimic clips onto humanoid22 (also exported as a Mixamo-style BVH
with a T-pose rest and as CMU-style ASF/AMC with bone axis frames, which the retargeter knows only by
their keypoint roles), and outlier correction on spiked clips.

    uv run python tools/retarget/retarget_report.py

Needs $GAITSTACK_DATA/mocap/deepmimic. Keypoint errors are RMS over frames and keypoints of each group
against the scaled, ground-aligned source; sliding and hovering are measured on the robot's soles
over stance frames detected on the source (both frames of a pair in stance).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import gaitstack
import numpy as np
from gaitstack.robot import RobotDescription
from gaitstack_retarget.asf_amc_loader import load_asf_amc
from gaitstack_retarget.asf_amc_writer import write_asf_amc
from gaitstack_retarget.bvh_writer import write_bvh
from gaitstack_retarget.clip_loading import load_clip
from gaitstack_retarget.deepmimic_loader import load_deepmimic
from gaitstack_retarget.preprocessing import clip_channels, detect_outliers, inject_spikes
from gaitstack_retarget.rest_pose import repose, t_pose_turns
from gaitstack_retarget.retarget_pipeline import retarget
from gaitstack_retarget.skeleton_roles import renaming
from gaitstack_robots import robot_folder

CLIPS = {
    "walk": "humanoid3d_walk.txt",
    "jog": "humanoid3d_jog.txt",
    "run": "humanoid3d_run.txt",
    "crouched walk": "humanoid3d_stealthy_walk.txt",
}
MIXAMO = renaming("deepmimic-humanoid3d", "humanik", prefix="mixamorig:")  # the clips under Mixamo names
ACCLAIM = renaming("deepmimic-humanoid3d", "acclaim-cmu")
SHARED = (gaitstack.data_dir() or Path("/nonexistent-GAITSTACK_DATA")) / "mocap" / "deepmimic"


def fmt(v, scale, digits=1):
    return "n/a (no stance)" if v is None else f"{v * scale:.{digits}f}"


def exports(clip, folder: Path) -> dict[str, object]:
    """{label: the clip written and read back}: a Mixamo-style BVH (T-pose rest, cm, Y up, ZXY) and a
    CMU-style ASF/AMC (T-pose rest, random bone axis frames, Acclaim bone names)."""
    t_pose = repose(clip, t_pose_turns(clip, ("left_shoulder", "right_shoulder")))
    bvh = write_bvh(t_pose, folder / "clip.bvh", names=MIXAMO, order="ZXY", units="cm", up_axis="y")
    rng = np.random.default_rng(0)
    axes = {bone: tuple(rng.uniform(-40, 40, 3)) for bone in ACCLAIM.values()}
    asf, amc = write_asf_amc(t_pose, folder / "clip.asf", folder / "clip.amc", names=ACCLAIM, axes=axes)
    return {"BVH, T-pose": load_clip(bvh), "ASF/AMC, T-pose, bone axes": load_asf_amc(asf, amc, fps=clip.fps)}


def main() -> None:
    robot = RobotDescription.from_folder(robot_folder("humanoid22"))
    print(
        "| clip | skeleton | method | foot lock | limit violations | clipped (joint map) | RMS feet / hands / pelvis [cm] | "
        "stance sliding [cm/s] | stance hovering [mm] | floor shift [mm] | heading error [deg] | time per frame [ms] | "
        "max head height [m] | vs the DeepMimic file [mm] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    folder = Path(tempfile.mkdtemp())
    for label, file in CLIPS.items():
        clip = load_deepmimic(SHARED / file)
        rows = [(clip, "", "joint-map", False), (clip, "", "ik", False), (clip, "", "ik", True)]
        rows += [(source, f" ({kind})", "ik", True) for kind, source in exports(clip, folder).items()]
        direct = {}
        for source, kind, method, lock in rows:
            result = retarget(source, robot, method, foot_lock=lock)
            m, e = result.metrics, result.metrics["rms_keypoint_error_m"]
            if not kind:
                direct[(method, lock)] = result
                agreement = "-"
            else:
                ref = direct[(method, lock)]
                common = [result.keypoint_names.index(n) for n in ref.keypoint_names]
                agreement = f"{np.abs(ref.robot_keypoints - result.robot_keypoints[:, common]).max() * 1e3:.4f}"
            print(
                f"| {label} | {m['source_skeleton']}{kind} | {method} | {'yes' if lock else 'no'} | "
                f"{m['joint_limit_violations']} | "
                f"{m['clipped_share_joint_map'] * 100:.1f} % | {e['feet'] * 100:.2f} / {e['hands'] * 100:.2f} / "
                f"{e['pelvis'] * 100:.2f} | {fmt(m['stance_sliding_m_per_s'], 100)} | "
                f"{fmt(m['stance_hovering_m'], 1000)} | {m['floor_shift_m'] * 1e3:.1f} | "
                f"{m['pelvis_heading_error_deg']:.1f} | {m['time_per_frame_s'] * 1e3:.2f} | "
                f"{m['max_head_height_m']:.2f} | {agreement} |",
                flush=True,
            )
    print("\nOutlier correction: 10 spikes of +-0.6 rad in random joint-rotation channels per clip, 5 seeds")
    print("\n| clip | rule | recall (mean, min) | clean samples flagged (mean, max) |")
    print("|---|---|---|---|")
    for label, file in CLIPS.items():
        clip = load_deepmimic(SHARED / file)
        for mode in ("values", "deviation"):
            rec, false = [], []
            for seed in range(5):
                spiked, mask = inject_spikes(clip, np.random.default_rng(seed), 10, 0.6)
                flags = detect_outliers(clip_channels(spiked), mode)
                rec.append((flags & mask).sum() / mask.sum())
                false.append(int((flags & ~mask).sum()))
            print(f"| {label} | {mode} | {np.mean(rec):.2f}, {np.min(rec):.2f} | {np.mean(false):.1f}, {max(false)} |")


if __name__ == "__main__":
    main()
