"""Lint of a robot folder, like MuJoCo Menagerie's model-directory test.

:func:`check_robot_folder` returns a list of problems (empty when the folder is sound):

* ``robot.toml`` validates; the MJCF compiles on flat ground; ``README.md`` exists;
* every robot.toml joint is a hinge or slide joint with an actuator; every actuator drives a listed
  joint; passive joints exist and have no actuator;
* torque limits equal the MJCF actuators' ``ctrlrange``;
* every pose lies within the joint ranges;
* the feet touch the ground (within ``height_tolerance``) at the stand pose and nominal height;
* Pinocchio builds the same model from the same MJCF: joint names and order, total mass, and
  foot positions equal to MuJoCo's within ``fk_tolerance`` at ``n_configs`` random configurations.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from gaitstack.errors import GaitstackError
from gaitstack.robot import RobotDescription


def _geom_bottom(model: mujoco.MjModel, data: mujoco.MjData, g: int) -> float:
    """Lowest world z [m] of a sphere, capsule or box geom."""
    z = data.geom_xpos[g, 2]
    size = model.geom_size[g]
    rot_z = data.geom_xmat[g].reshape(3, 3)[2]  # world z row: z-components of the geom's axes
    kind = model.geom_type[g]
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        return z - size[0]
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        return z - size[0] - abs(rot_z[2]) * size[1]
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        return z - float(np.abs(rot_z) @ size)
    return z - model.geom_rbound[g]


def check_robot_folder(
    folder: Path | str,
    *,
    n_configs: int = 25,
    fk_tolerance: float = 1e-6,
    height_tolerance: float = 0.01,
    seed: int = 0,
) -> list[str]:
    folder = Path(folder)
    problems: list[str] = []
    try:
        robot = RobotDescription.from_folder(folder)
    except GaitstackError as exc:
        return [exc.message]
    if not (folder / "README.md").is_file() or not (folder / "README.md").read_text().strip():
        problems.append(f"{folder}: README.md is missing or empty")
    from gaitstack.world.builder import build_world
    from gaitstack.world.flat import FlatGround, FlatParams

    try:
        world = build_world(robot, [("flat", FlatGround(FlatParams()))])
    except GaitstackError as exc:
        return problems + [exc.message]
    raw = mujoco.MjModel.from_xml_path(str(robot.mjcf_path))
    model = world.model

    listed = set(robot.joint_names) | set(robot.config.passive_joints)
    for j in range(raw.njnt):
        name = raw.joint(j).name
        if raw.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            continue
        if name not in listed:
            problems.append(f"joint '{name}' is neither in joint_groups nor in passive_joints")
    actuated = {raw.joint(int(raw.actuator_trnid[a, 0])).name: a for a in range(raw.nu)}
    for name in robot.config.passive_joints:
        if mujoco.mj_name2id(raw, mujoco.mjtObj.mjOBJ_JOINT, name) < 0:
            problems.append(f"passive joint '{name}' is not in the MJCF")
        if name in actuated:
            problems.append(f"passive joint '{name}' has an actuator")
    extra = set(actuated) - set(robot.joint_names)
    if extra:
        problems.append(f"actuators drive joints not in joint_groups: {sorted(extra)}")
    for name, limit in zip(robot.joint_names, robot.torque_limits, strict=True):
        a = actuated.get(name)
        if a is None:
            continue
        lo, hi = raw.actuator_ctrlrange[a]
        if not (raw.actuator_ctrllimited[a] and np.isclose(lo, -limit) and np.isclose(hi, limit)):
            problems.append(f"torque limit of '{name}' is {limit} in robot.toml but ctrlrange [{lo}, {hi}] in the MJCF")

    idx = world.indices
    for pose in robot.config.poses:
        values = robot.pose(pose)
        for name, value, jq in zip(robot.joint_names, values, idx.joint_qpos, strict=True):
            j = int(np.flatnonzero(model.jnt_qposadr == jq)[0])
            if model.jnt_limited[j]:
                lo, hi = model.jnt_range[j]
                if not lo - 1e-9 <= value <= hi + 1e-9:
                    problems.append(f"pose '{pose}': {name} = {value} is outside its range [{lo}, {hi}]")

    data = world.make_data()
    bottoms = [_geom_bottom(model, data, g) for g in idx.foot_geoms]
    lowest = min(bottoms)
    if abs(lowest) > height_tolerance:
        problems.append(
            f"at the stand pose and nominal_base_height {robot.nominal_base_height} m the lowest foot is "
            f"{lowest * 1000:.1f} mm from the ground (tolerance {height_tolerance * 1000:.0f} mm)"
        )
    problems += _pinocchio_parity(robot, raw, n_configs, fk_tolerance, seed)
    return problems


def _pinocchio_parity(
    robot: RobotDescription, raw: mujoco.MjModel, n_configs: int, tolerance: float, seed: int
) -> list[str]:
    import pinocchio as pin

    from gaitstack.pinocchio_model import (
        build_pinocchio_model,
        frame_positions,
        joint_names,
        mujoco_to_pinocchio_q,
    )

    problems = []
    try:
        pmodel = build_pinocchio_model(robot)
    except GaitstackError as exc:
        return [exc.message]
    mj_names = [raw.joint(j).name for j in range(raw.njnt)]
    if joint_names(pmodel) != mj_names or pmodel.nq != raw.nq or pmodel.nv != raw.nv:
        problems.append(
            f"Pinocchio joints {joint_names(pmodel)} (nq {pmodel.nq}) differ from MuJoCo's {mj_names} (nq {raw.nq})"
        )
        return problems
    mass_pin, mass_mj = pin.computeTotalMass(pmodel), float(raw.body_mass.sum())
    if abs(mass_pin - mass_mj) > 1e-9 * max(mass_mj, 1.0):
        problems.append(f"total mass: Pinocchio {mass_pin} kg, MuJoCo {mass_mj} kg")
    rng = np.random.default_rng(seed)
    pdata = pmodel.createData()
    mdata = mujoco.MjData(raw)
    worst = 0.0
    for _ in range(n_configs):
        q = raw.qpos0.copy()
        for j in range(raw.njnt):
            adr = raw.jnt_qposadr[j]
            if raw.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
                quat = rng.normal(size=4)
                q[adr : adr + 7] = [*rng.uniform(-1, 1, 3), *(quat / np.linalg.norm(quat))]
            else:
                lo, hi = raw.jnt_range[j] if raw.jnt_limited[j] else (-np.pi, np.pi)
                q[adr] = rng.uniform(lo, hi)
        mdata.qpos[:] = q
        mujoco.mj_kinematics(raw, mdata)
        mj_feet = np.array([mdata.site(s).xpos for s in robot.foot_sites])  # (n_feet, 3)
        pin_feet = frame_positions(pmodel, pdata, mujoco_to_pinocchio_q(q), list(robot.foot_sites))
        worst = max(worst, float(np.abs(mj_feet - pin_feet).max()))
    if worst > tolerance:
        problems.append(
            f"foot positions: Pinocchio and MuJoCo differ by up to {worst:.3g} m (tolerance {tolerance:g} m)"
        )
    return problems
