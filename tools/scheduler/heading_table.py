"""Issue 18's heading comparison on the fire-scene course: the method's heading from the passable mask (the path
through its rows' midpoints, ``heading.mask_heading``) against the centre line of the passable ground points
(``heading.ground_heading``), from humanoid22's head camera at known yaw and lateral offsets.

    uv run python tools/scheduler/heading_table.py [--noise heavy] [--perceptor depth-geometry]

The camera stands on the flat floor before the ramp and before the staircase, where the passable ground ahead is
the feature between the racks (the corridor runs along +x), at every combination of yaw offsets (-20 to +20 deg) and
lateral offsets (-0.3 to +0.3 m): the heading that points the robot along the corridor is minus its yaw. Prints the
mean and worst absolute error of each method [deg] and the share of frames whose error is under 5 deg.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

YAWS_DEG = (-20.0, -10.0, 0.0, 10.0, 20.0)
LATERAL_M = (-0.3, 0.0, 0.3)


def main() -> None:
    import gaitstack
    import mujoco
    from gaitstack import RGBDCamera, RobotDescription, build_world, get_registry
    from gaitstack_perception.camera_model import CameraModel
    from gaitstack_scheduler.heading import ground_heading, mask_heading

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--noise", default="heavy", choices=("none", "light", "heavy"))
    parser.add_argument("--perceptor", default="depth-geometry")
    parser.add_argument("--manifest", default="integration/manifests/perceive-humanoid22-fire-scene.toml")
    args = parser.parse_args()
    # the course, the robot and the head camera of the perception scenario, the camera carried by hand
    manifest = gaitstack.load_manifest(args.manifest)
    registry = get_registry()
    robot = RobotDescription.from_folder(manifest.robot.spec.folder)
    terrains = [(r.spec.name, r.spec.factory(r.params)) for r in manifest.terrains]
    course = next(r.params for r in manifest.terrains if hasattr(r.params, "course_features"))
    ramp, stairs = (start for start, _, _ in course.course_features()[:2])
    places_x = (ramp - 2.2, ramp - 1.4, stairs - 2.2, stairs - 1.4)  # on the flat floor before each
    camera = RGBDCamera(manifest.task.params.camera_params(noise=args.noise))
    world = build_world(robot, terrains, seed=manifest.model.seed, sensors=[("head", camera)])
    camera.reset(world)
    spec = registry.get("perceptors", args.perceptor)
    perceptor = spec.factory(spec.params())
    data = mujoco.MjData(world.model)
    ix = world.indices
    errors: dict[str, list[float]] = {
        "mask (method)": [],
        "ground points 2-4.5 m (default)": [],
        "ground points 0.5-3 m": [],
    }
    for x in places_x:
        for y in LATERAL_M:
            for yaw_deg in YAWS_DEG:
                yaw = math.radians(yaw_deg)
                qpos = world.initial_qpos.copy()
                qpos[ix.base_qpos : ix.base_qpos + 3] = [
                    x,
                    y,
                    world.ground_height(x, y) + robot.config.nominal_base_height,
                ]
                qpos[ix.base_qpos + 3 : ix.base_qpos + 7] = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
                data.qpos[:] = qpos
                mujoco.mj_forward(world.model, data)
                reading = camera.read(world, data)
                estimate = perceptor.perceive(reading, CameraModel.from_reading(reading))
                truth = -yaw
                mask = estimate.passable_mask if estimate.passable_mask is not None else np.zeros((1, 1), bool)
                errors["mask (method)"].append(abs(math.degrees(mask_heading(mask) - truth)))
                pts = estimate.passable_points
                errors["ground points 2-4.5 m (default)"].append(abs(math.degrees(ground_heading(pts) - truth)))
                errors["ground points 0.5-3 m"].append(abs(math.degrees(ground_heading(pts, 0.5, 3.0) - truth)))
    camera.close()
    n = len(errors["mask (method)"])
    where = tuple(round(x, 2) for x in places_x)
    print(f"{args.perceptor}, noise {args.noise}: {n} frames (x {where} m, y {LATERAL_M} m, yaw {YAWS_DEG} deg)")
    print("| heading from | mean abs error [deg] | worst [deg] | frames within 5 deg |")
    print("|---|---|---|---|")
    for name, e in errors.items():
        e_arr = np.array(e)
        print(f"| {name} | {e_arr.mean():.1f} | {e_arr.max():.1f} | {np.mean(e_arr < 5.0):.2f} |")


if __name__ == "__main__":
    main()
