"""Perception per frame on one thread: rendering a labelled warehouse frame and each backend.

Frames: 10 held-out scenes x 3 poses (terrain classes in turn) at each size, heavy noise; every
backend sees the same frames (the segmenter timed alone, without its depth-geometry fusion); medians and 90th percentiles over the frames, one thread for OpenCV
and BLAS (``pin_threads``), which is how the perceptors run by default.

    uv run python tools/bench/bench_perception.py [--scenes 10]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=10)
    args = parser.parse_args()
    from gaitstack import NOISE_PROFILES, noisy_depth
    from gaitstack_perception.depth_geometry import DepthGeometry
    from gaitstack_perception.scene_classes import TERRAIN_CLASSES
    from gaitstack_perception.scene_render import SceneRenderer
    from gaitstack_perception.terrain_eval import HELD_OUT_SEED, draw_pose
    from gaitstack_perception.threads import pin_threads
    from gaitstack_perception.warehouse_scene import build_scene

    pin_threads(1)
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, one thread")
    from gaitstack_perception.segmenter import MODELS, Segmenter, SegmenterParams

    segmenter = Segmenter(SegmenterParams(fuse_geometry=False)) if (MODELS / "segmenter.onnx").is_file() else None
    print(
        "| size | render RGB + depth + labels [ms] | depth-geometry [ms] median / p90 | segmenter net + instances [ms] median / p90 | frames |"
    )
    print("|---|---|---|---|---|")
    heavy = NOISE_PROFILES["heavy"]
    for size in ((160, 120), (320, 240)):
        render_t, dg_t, seg_t = [], [], []
        perceptor = DepthGeometry()
        for k in range(args.scenes):
            rng = np.random.default_rng(HELD_OUT_SEED + k)
            spec, _ = build_scene(rng, TERRAIN_CLASSES[k % 4])
            renderer = SceneRenderer(spec, *size)
            for _ in range(3):
                nominal, rendered = draw_pose(rng, heavy["tilt_deg"])
                t0 = time.perf_counter()
                frame = renderer.render(rendered)
                render_t.append(time.perf_counter() - t0)
                depth = noisy_depth(frame.depth, heavy["depth_noise"], heavy["dropout"], rng)
                camera = renderer.camera_model(nominal)
                t0 = time.perf_counter()
                perceptor.perceive({"depth": depth}, camera)
                dg_t.append(time.perf_counter() - t0)
                if segmenter is not None:
                    t0 = time.perf_counter()
                    segmenter.perceive({"rgb": frame.rgb, "depth": depth})
                    seg_t.append(time.perf_counter() - t0)
            renderer.close()
        r, d = np.array(render_t) * 1e3, np.array(dg_t) * 1e3
        g = np.array(seg_t) * 1e3 if seg_t else None
        seg = f"{np.median(g):.1f} / {np.percentile(g, 90):.1f}" if g is not None else "no model"
        print(
            f"| {size[0]}x{size[1]} | {np.median(r):.1f} | {np.median(d):.1f} / {np.percentile(d, 90):.1f} | {seg} | {len(d)} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
