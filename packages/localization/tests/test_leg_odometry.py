"""Leg odometry on a real walk: a1 trotting under convex MPC, its recorded signals replayed."""

from __future__ import annotations

import math

import numpy as np
import pytest
from gaitstack import RobotState

pytest.importorskip("gaitstack_mpc")
pytest.importorskip("gaitstack_robots")

TROT = """name = "leg-odometry"
[robot]
name = "a1"
[world]
terrain = [{ name = "flat", params = { friction = 0.8 } }]
[controller]
name = "convex-mpc"
params = { gait = "trot" }
[task]
name = "track-velocity"
params = { duration = 6.0, stand_time = 1.0, command = [0.3, 0.0, 0.2] }
[run]
physics_dt = 0.001
control_dt = 0.002
"""


@pytest.mark.slow
def test_leg_odometry_follows_a_trot_within_a_few_percent_of_its_path():
    import gaitstack
    from gaitstack_localization.odometry import Odometry, OdometryParams

    rec = gaitstack.run(gaitstack.loads_manifest(TROT), write=False).recording
    truth = np.column_stack([rec.base_pos[:, 0], rec.base_pos[:, 1], rec.rpy[:, 2]])
    exact = OdometryParams(source="legs", yaw_rate_sigma=0.0, scale_sigma=0.0, yaw_scale_sigma=0.0, yaw_bias_sigma=0.0)
    odo = Odometry(exact)
    odo.reset(truth[0], float(rec.t[0]), np.random.default_rng(0))
    poses = []
    for k in range(len(rec.t)):
        state = RobotState(
            float(rec.t[k]),
            rec.base_pos[k],
            rec.base_quat[k],
            rec.base_lin_vel[k],
            rec.base_ang_vel[k],
            rec.q[k],
            rec.qd[k],
            rec.tau[k],
            rec.foot_pos[k],
            rec.foot_contact[k],
        )
        poses.append(odo.update(truth[k], float(rec.t[k]), state))
    poses = np.array(poses)
    path = float(np.linalg.norm(np.diff(truth[:, :2], axis=0), axis=1).sum())
    error = np.linalg.norm(poses[-1, :2] - truth[-1, :2])
    print(
        f"leg odometry: {error:.3f} m after {path:.2f} m ({100 * error / path:.1f} %), yaw {poses[-1, 2] - truth[-1, 2]:+.4f} rad"
    )
    assert path > 1.0  # it walked (0.3 m/s for 5 s, turning)
    assert error < 0.05 * path, (error, path)  # feet that slip a little
    assert abs(math.remainder(poses[-1, 2] - truth[-1, 2], 2 * math.pi)) < 0.02  # the gyro, integrated
    assert odo.stance_steps > 0.9 * len(rec.t)  # a trot has a foot down at almost every tick
