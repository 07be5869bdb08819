"""lidar-2d: time per scan beside the run loop's step time, on one core.

a1 standing in a walled room (the generated map's walls as boxes, 40 x 40 m, 60 blocks); 270 deg at
0.25 deg (1081 beams) and at 0.5 deg (541 beams), 30 m range; 200 scans each, median and p90; the run
loop's time per control tick measured in the same process without a sensor.

    uv run python tools/bench/bench_lidar.py
"""

from __future__ import annotations

import time

import numpy as np


def main() -> None:
    import gaitstack
    import mujoco

    terrain = ", ".join(
        f'{{ name = "box", params = {{ position = [{x:.2f}, {y:.2f}], size = [0.6, 0.6, 1.0] }} }}'
        for x, y in np.random.default_rng(0).uniform(-18, 18, size=(60, 2))
        if abs(x) > 1 or abs(y) > 1
    )
    base = f"""name = "bench-lidar"
[robot]
name = "a1"
[world]
terrain = [{{ name = "flat" }}, {terrain}]
[controller]
name = "pd-hold"
[task]
name = "stand"
params = {{ duration = 2.0 }}
"""
    stack = gaitstack.build(gaitstack.loads_manifest(base))
    t0 = time.perf_counter()
    result = stack.run(write=False)
    tick = (time.perf_counter() - t0) / result.recording.n
    print("| beams | scan [ms] median / p90 | run-loop tick [ms] | scan / tick |")
    print("|---|---|---|---|")
    for resolution in (0.25, 0.5):
        text = base + f'[[sensors]]\nname = "lidar-2d"\nid = "scan"\nparams = {{ resolution = {resolution} }}\n'
        stack = gaitstack.build(gaitstack.loads_manifest(text))
        _, sensor = stack.sensors[0]
        sensor.reset(stack.world)
        data = stack.world.make_data()
        mujoco.mj_forward(stack.world.model, data)
        times = []
        for _ in range(200):
            start = time.perf_counter()
            sensor.read(stack.world, data)
            times.append(time.perf_counter() - start)
        ms = np.array(times) * 1e3
        print(
            f"| {len(sensor.angles)} | {np.median(ms):.3f} / {np.percentile(ms, 90):.3f} | {tick * 1e3:.3f} | "
            f"{np.median(ms) / (tick * 1e3):.2f} |"
        )


if __name__ == "__main__":
    main()
