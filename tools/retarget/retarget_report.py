"""The issue's tables: the four DeepMimic clips onto humanoid22 (also under Mixamo's joint names, which
the retargeter knows only by their keypoint roles), and outlier correction on spiked clips.

    uv run python tools/retarget/retarget_report.py

Needs $GAITSTACK_DATA/mocap/deepmimic. Keypoint errors are RMS over frames and keypoints of each group
against the scaled, ground-aligned source; sliding and hovering are measured on the robot's soles
over stance frames detected on the source (both frames of a pair in stance).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import gaitstack
import numpy as np
from gaitstack.robot import RobotDescription
from gaitstack_retarget.deepmimic_loader import load_deepmimic
from gaitstack_retarget.motion_clip import Skeleton
from gaitstack_retarget.preprocessing import clip_channels, detect_outliers, inject_spikes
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
SHARED = (gaitstack.data_dir() or Path("/nonexistent-GAITSTACK_DATA")) / "mocap" / "deepmimic"


def fmt(v, scale, digits=1):
    return "n/a (no stance)" if v is None else f"{v * scale:.{digits}f}"


def main() -> None:
    robot = RobotDescription.from_folder(robot_folder("humanoid22"))
    print(
        "| clip | skeleton | method | foot lock | limit violations | clipped (joint map) | RMS feet / hands / pelvis [cm] | "
        "stance sliding [cm/s] | stance hovering [mm] | floor shift [mm] | heading error [deg] | time per frame [ms] | "
        "max head height [m] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for label, file in CLIPS.items():
        clip = load_deepmimic(SHARED / file)
        sk = clip.skeleton
        mixamo = dataclasses.replace(
            clip, skeleton=Skeleton(tuple(MIXAMO.get(n, n) for n in sk.names), sk.parents, sk.offsets)
        )
        for source, method, lock in (
            (clip, "joint-map", False),
            (clip, "ik", False),
            (clip, "ik", True),
            (mixamo, "ik", True),
        ):
            m = retarget(source, robot, method, foot_lock=lock).metrics
            e = m["rms_keypoint_error_m"]
            print(
                f"| {label} | {m['source_skeleton']} | {method} | {'yes' if lock else 'no'} | {m['joint_limit_violations']} | "
                f"{m['clipped_share_joint_map'] * 100:.1f} % | {e['feet'] * 100:.2f} / {e['hands'] * 100:.2f} / "
                f"{e['pelvis'] * 100:.2f} | {fmt(m['stance_sliding_m_per_s'], 100)} | "
                f"{fmt(m['stance_hovering_m'], 1000)} | {m['floor_shift_m'] * 1e3:.1f} | "
                f"{m['pelvis_heading_error_deg']:.1f} | {m['time_per_frame_s'] * 1e3:.2f} | "
                f"{m['max_head_height_m']:.2f} |",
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
