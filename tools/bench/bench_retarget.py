"""Retargeting time per frame, IK against joint mapping, on one core.

The DeepMimic walk clip (read through ``GAITSTACK_DATA``) onto humanoid22: ``joint-map`` (analytic
per-joint mapping, the IK's seed), ``ik`` (damped least squares on the keypoints) and ``ik`` with foot
lock; each method three times, interleaved, median of the three; time per frame in ms and the ratio to
the joint mapping. The clip's keypoint error and iteration count are printed beside so a speed-up that
changes the answer shows.

    GAITSTACK_DATA=/path/to/data uv run python tools/bench/bench_retarget.py   # the folder holding mocap/deepmimic
    ... bench_retarget.py --clips walk,jog,run,stealthy_walk                    # several clips, one table each
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def main() -> None:
    import gaitstack
    from gaitstack.robot import RobotDescription
    from gaitstack_retarget.deepmimic_loader import load_deepmimic
    from gaitstack_retarget.retarget_pipeline import retarget
    from gaitstack_robots import robot_folder

    parser = argparse.ArgumentParser()
    parser.add_argument("--clips", default="walk", help="DeepMimic clip names, comma-separated (humanoid3d_<name>.txt)")
    args = parser.parse_args()
    data = gaitstack.data_dir()
    if data is None:
        raise SystemExit("set GAITSTACK_DATA to the folder holding mocap/deepmimic (see the README)")
    robot = RobotDescription.from_folder(robot_folder("humanoid22"))
    for clip_name in args.clips.split(","):
        clip = load_deepmimic(data / "mocap" / "deepmimic" / f"humanoid3d_{clip_name}.txt")
        runs = {"joint-map": ("joint-map", False), "ik": ("ik", False), "ik + foot lock": ("ik", True)}
        times: dict[str, list[float]] = {k: [] for k in runs}
        metrics = {}
        for _ in range(3):
            for name, (method, lock) in runs.items():
                start = time.perf_counter()
                result = retarget(clip, robot, method, foot_lock=lock)
                times[name].append((time.perf_counter() - start) / clip.n_frames)
                metrics[name] = result.metrics
        base = float(np.median(times["joint-map"]))
        print(f"\nclip: {clip_name}, {clip.n_frames} frames at {clip.fps:.0f} Hz")
        print(
            "| method | ms per frame (median of 3) | / joint-map | pelvis / feet RMS [mm] | IK iterations per frame |"
        )
        print("|---|---|---|---|---|")
        for name in runs:
            t = float(np.median(times[name]))
            m = metrics[name]
            rms = m["rms_keypoint_error_m"]
            print(
                f"| {name} | {t * 1e3:.2f} | {t / base:.1f}x | {rms['pelvis'] * 1e3:.1f} / {rms['feet'] * 1e3:.1f} | "
                f"{m['ik_iterations_mean']:.1f} |"
            )


if __name__ == "__main__":
    main()
