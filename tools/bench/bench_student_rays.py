"""The student's onboard rays (issue 23, phase 4): ms per robot for the 24 x 32 ray-cast depth and the 45-beam terrain
lidar (mj_multiRay) on the latent-action manifest's curriculum grid (one heightfield) and on flat ground, beside the
environment step. Medians of 5 rounds of 20 reads x 16 robots, one process.

    uv run python tools/bench/bench_student_rays.py
"""

from __future__ import annotations

import time

import gaitstack
import numpy as np
from gaitstack_primitives.env_params import LocomotionEnvParams
from gaitstack_tvae.latent_action import LatentActionParams
from gaitstack_tvae.latent_action_batch import LatentActionBatch
from gaitstack_tvae.onboard_rays import DepthRays, DepthRaysParams, TerrainLidar, TerrainLidarParams

m = gaitstack.load_manifest("integration/manifests/train-a1-latent-adaptive.toml")
p = m.task.params.env.model_copy(update={"robot": "a1"})
b = LatentActionBatch(p, m.task.params.latent, 16, 0)
b.reset()
depth, lidar = DepthRays(DepthRaysParams(), b.ix.base_body), TerrainLidar(TerrainLidarParams(), b.ix.base_body)
flat = LatentActionBatch(LocomotionEnvParams(robot="a1"), LatentActionParams(), 16, 0)
flat.reset()
for name, batch, fn in (
    ("curriculum grid: depth 24x32", b, depth.read),
    ("curriculum grid: lidar 45", b, lidar.read),
    ("flat: depth 24x32", flat, depth.read),
    ("flat: lidar 45", flat, lidar.read),
):
    ts = []
    for _round in range(5):
        t = time.perf_counter()
        for _ in range(20):
            for d in batch.datas:
                fn(batch.model, d)
        ts.append((time.perf_counter() - t) / (20 * 16))
    print(name, f"{np.median(ts) * 1e3:.3f} ms per robot")
a = np.zeros((16, 29))
ts = []
for _round in range(5):
    t = time.perf_counter()
    for _ in range(20):
        b.step(a)
    ts.append((time.perf_counter() - t) / (20 * 16))
print("curriculum grid: env step", f"{np.median(ts) * 1e3:.3f} ms per robot")
