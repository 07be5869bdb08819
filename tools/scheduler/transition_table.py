"""Issue 18's transition figures: commanded joint jerk and peak torque rate of the method's linear interpolation
against the quintic, for humanoid22 switching mid-stride out of its walk into the standing pose and on from the
standing pose to the crouching pose (the transition path walk -> stand -> crouch).

    uv run python tools/scheduler/transition_table.py [--phases 24] [--primitive humanoid22-walk]

Switch points: ``--phases`` phases spread over the walk's cycle (the library primitive's reference on its control
grid); the targets' velocity and acceleration there by central differences of the cycle. Durations from
``transition_duration`` (the walk's cycle as the gait cycle), the same for both shapes. PD gains: the ``kp`` the
primitive plays (its primitive.json), so the torque-rate proxy is ``kp x`` the jump of the target
velocity per second (``transitions.smoothness``, sampled at 1 ms). Prints a markdown table: median and worst over the
switch phases, and the quintic's share of the linear's.
"""

from __future__ import annotations

import argparse

import numpy as np


def main() -> None:
    from gaitstack import RobotDescription, get_registry
    from gaitstack_primitives.gait_library import find_primitive
    from gaitstack_scheduler.transitions import JointTrajectory, smoothness, transition_duration

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--phases", type=int, default=24)
    parser.add_argument("--primitive", default="humanoid22-walk")
    args = parser.parse_args()
    primitive = find_primitive(args.primitive)
    folder, meta = primitive.folder, primitive.meta
    robot = RobotDescription.from_folder(get_registry().get("robots", meta["robot"]).folder)
    kp = np.asarray(meta["action"]["kp"])  # (n,) the gains the primitive plays, per joint
    pose = {name: np.array(robot.pose(name)) for name in ("stand", "crouch")}
    ref = np.load(folder / meta["reference"]["file"])["q"]  # (T, n) one cycle on the control grid
    dt = float(meta["reference"]["control_dt"])
    period = float(meta["reference"]["period_s"])
    vel = (np.roll(ref, -1, axis=0) - np.roll(ref, 1, axis=0)) / (2 * dt)
    acc = (np.roll(ref, -1, axis=0) - 2 * ref + np.roll(ref, 1, axis=0)) / (dt * dt)
    cases: dict[str, list[tuple[dict, dict, float]]] = {"walk -> stand (mid-stride)": [], "stand -> crouch": []}
    for k in np.linspace(0, len(ref), args.phases, endpoint=False).astype(int):
        q0, v0, a0 = ref[k], vel[k], acc[k]
        T = transition_duration(pose["stand"] - q0, v0, cycle=period)
        linear = smoothness(JointTrajectory(q0, pose["stand"], T, "linear"), kp, before=v0)
        quintic = smoothness(JointTrajectory(q0, pose["stand"], T, "quintic", v0, a0), kp, before=v0)
        cases["walk -> stand (mid-stride)"].append((linear, quintic, T))
    T = transition_duration(pose["crouch"] - pose["stand"], cycle=period)
    linear = smoothness(JointTrajectory(pose["stand"], pose["crouch"], T, "linear"), kp)
    quintic = smoothness(JointTrajectory(pose["stand"], pose["crouch"], T, "quintic"), kp)
    cases["stand -> crouch"].append((linear, quintic, T))
    print(f"{args.primitive}: {args.phases} switch phases over its {period:.2f} s cycle; kp from its primitive.json")
    print(
        "| transition | duration [s] | peak jerk linear / quintic [rad/s^3] | quintic / linear | "
        "peak torque rate linear / quintic [N m/s] | quintic / linear |"
    )
    print("|---|---|---|---|---|---|")
    for name, rows in cases.items():
        for label, pick in (("median", np.median), ("worst", np.max)):
            if len(rows) == 1 and label == "worst":
                continue
            tag = f"{name}, {label} over phases" if len(rows) > 1 else name
            jl, jq = pick([r[0]["peak_jerk"] for r in rows]), pick([r[1]["peak_jerk"] for r in rows])
            tl = pick([r[0]["peak_torque_rate"] for r in rows])
            tq = pick([r[1]["peak_torque_rate"] for r in rows])
            dur = pick([r[2] for r in rows])
            print(f"| {tag} | {dur:.2f} | {jl:.3g} / {jq:.3g} | {jq / jl:.4f} | {tl:.3g} / {tq:.3g} | {tq / tl:.4f} |")


if __name__ == "__main__":
    main()
