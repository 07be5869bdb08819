"""Compose a robot MJCF and terrain features into one MuJoCo model with ``mujoco.MjSpec``.

The robot's actuators become joint-space PD servos evaluated inside MuJoCo at every physics step:
each actuator is an affine ``general`` actuator with

``force = g * ctrl - kp * q - kd * qd``,  ``g = kp`` (or 1 when ``kp = 0``),
``ctrl = (kp * q_ref + kd * qd_ref + tau_ff) / g``,

clipped to the torque limit by ``forcerange``. This is exactly the :class:`~gaitstack.types.JointCommand`
law, at physics rate, with no Python in the inner loop; ``implicitfast`` integrates the damping
term implicitly, so stiff gains stay stable at 1 kHz.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from gaitstack.errors import RobotModelError
from gaitstack.robot import RobotDescription, RobotParams
from gaitstack.world.terrain import Terrain


@dataclass
class RobotIndices:
    """Where the robot's quantities live in the compiled model's arrays."""

    base_body: int
    base_qpos: int  # qpos[base_qpos : base_qpos + 7] is (x, y, z, qw, qx, qy, qz)
    base_dof: int  # qvel[base_dof : base_dof + 6] is (v_world, omega_body)
    joint_qpos: np.ndarray  # (n,) qpos addresses of the actuated joints in robot.toml order
    joint_dof: np.ndarray  # (n,) qvel addresses
    actuators: np.ndarray  # (n,) actuator ids, in robot.toml joint order
    foot_sites: np.ndarray  # (n_feet,)
    foot_geoms: np.ndarray  # (n_feet,)
    robot_geoms: np.ndarray  # every geom of the robot's bodies
    robot_bodies: np.ndarray


@dataclass
class World:
    """A compiled world: model, robot description, its indices and the terrain features."""

    model: mujoco.MjModel
    robot: RobotDescription
    indices: RobotIndices
    terrains: list[tuple[str, Terrain]]
    initial_qpos: np.ndarray
    spec: mujoco.MjSpec = field(repr=False)
    terrain_of_geom: np.ndarray | None = field(default=None, repr=False)  # (ngeom,) terrain index or -1

    def ground_height(self, x: float, y: float) -> float:
        """Terrain surface height at (x, y) [m]: the highest feature there, 0 where none."""
        heights = [t.height_at(x, y) for _, t in self.terrains]
        best = max(heights, default=-math.inf)
        return best if math.isfinite(best) else 0.0

    def ground_heights(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """``ground_height`` of many points, x and y (N,) [m] -> (N,) [m], one lookup per feature."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        best = np.full(x.shape, -np.inf)
        for _, t in self.terrains:
            np.maximum(best, t.heights_at(x, y), out=best)
        return np.where(np.isfinite(best), best, 0.0)

    def make_data(self) -> mujoco.MjData:
        data = mujoco.MjData(self.model)
        data.qpos[:] = self.initial_qpos
        mujoco.mj_forward(self.model, data)
        return data


def load_robot_spec(robot: RobotDescription) -> mujoco.MjSpec:
    """Parse a robot's MJCF into a spec, turning parser errors into a RobotModelError."""
    path = robot.mjcf_path
    if not path.is_file():
        raise RobotModelError(
            f"MJCF file '{path.name}' named in robot.toml does not exist",
            where=str(robot.folder),
            fix="Fix 'mjcf' in robot.toml",
        )
    try:
        return mujoco.MjSpec.from_file(str(path))
    except Exception as exc:
        raise RobotModelError(
            f"MJCF does not compile: {str(exc).strip()}",
            where=str(path),
            fix="Open it with 'python -m mujoco.viewer' or fix the element named above",
        ) from None


def _configure_pd_actuators(spec: mujoco.MjSpec, robot: RobotDescription) -> None:
    by_joint = {a.target: a for a in spec.actuators}
    limits = dict(zip(robot.joint_names, robot.torque_limits, strict=True))
    for joint in robot.joint_names:
        actuator = by_joint.get(joint)
        if actuator is None:
            raise RobotModelError(
                f"joint '{joint}' of robot.toml has no actuator in the MJCF",
                where=str(robot.mjcf_path),
                choices=by_joint,
                got=joint,
                fix='Add <motor joint="..."/> for it under <actuator>',
            )
        actuator.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        actuator.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        actuator.gainprm[0] = 1.0
        actuator.biasprm[:3] = [0.0, 0.0, 0.0]
        actuator.gear[0] = 1.0
        actuator.ctrllimited = 0
        actuator.forcelimited = 1
        actuator.forcerange = [-limits[joint], limits[joint]]


def _add_scene(spec: mujoco.MjSpec, robot: RobotDescription) -> None:
    spec.worldbody.add_light(
        name="gaitstack_sun",
        pos=[0, 0, 6],
        dir=[0.2, 0.2, -1],
        castshadow=False,
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        diffuse=[0.8, 0.8, 0.8],
    )
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    if not any(t.type == mujoco.mjtTexture.mjTEXTURE_SKYBOX for t in spec.textures):
        # a sky beyond the ground plane's edge (without one, the far side of the horizon renders black)
        spec.add_texture(
            name="gaitstack_sky",
            type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
            builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
            width=256,
            height=256,
            rgb1=[0.55, 0.68, 0.82],
            rgb2=[0.15, 0.2, 0.3],
        )
    base = spec.body(robot.config.base_body)
    if base is None:
        raise RobotModelError(
            f"base_body '{robot.config.base_body}' is not a body of the MJCF",
            where=str(robot.folder / "robot.toml"),
            choices=[b.name for b in spec.bodies if b.name],
            got=robot.config.base_body,
        )
    spec.worldbody.add_camera(
        name="gaitstack_track",
        mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
        pos=[0.0, -2.2, 0.9],
        xyaxes=[1, 0, 0, 0, 0.4, 1],
    )
    spec.visual.global_.offwidth = max(spec.visual.global_.offwidth, 640)
    spec.visual.global_.offheight = max(spec.visual.global_.offheight, 480)


def _indices(model: mujoco.MjModel, robot: RobotDescription) -> RobotIndices:
    def ident(kind: mujoco.mjtObj, name: str, what: str) -> int:
        i = mujoco.mj_name2id(model, kind, name)
        if i < 0:
            raise RobotModelError(
                f"{what} '{name}' named in robot.toml is not in the MJCF",
                where=str(robot.folder / "robot.toml"),
            )
        return i

    base = ident(mujoco.mjtObj.mjOBJ_BODY, robot.config.base_body, "base body")
    free = [
        j for j in range(model.njnt) if model.jnt_bodyid[j] == base and model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE
    ]
    if not free:
        raise RobotModelError(
            f"base body '{robot.config.base_body}' has no free joint",
            where=str(robot.mjcf_path),
            fix="Add <freejoint/> to the base body",
        )
    joints = [ident(mujoco.mjtObj.mjOBJ_JOINT, j, "joint") for j in robot.joint_names]
    actuator_of_joint = {int(model.actuator_trnid[a, 0]): a for a in range(model.nu)}
    bodies = [b for b in range(model.nbody) if _descends(model, b, base)]
    geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] in set(bodies)]
    return RobotIndices(
        base_body=base,
        base_qpos=int(model.jnt_qposadr[free[0]]),
        base_dof=int(model.jnt_dofadr[free[0]]),
        joint_qpos=model.jnt_qposadr[joints].astype(int),
        joint_dof=model.jnt_dofadr[joints].astype(int),
        actuators=np.array([actuator_of_joint[j] for j in joints], dtype=int),
        foot_sites=np.array([ident(mujoco.mjtObj.mjOBJ_SITE, s, "foot site") for s in robot.foot_sites], dtype=int),
        foot_geoms=np.array([ident(mujoco.mjtObj.mjOBJ_GEOM, g, "foot geom") for g in robot.foot_geoms], dtype=int),
        robot_geoms=np.array(geoms, dtype=int),
        robot_bodies=np.array(bodies, dtype=int),
    )


def _descends(model: mujoco.MjModel, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = int(model.body_parentid[body])
    return ancestor == 0


def build_world(
    robot: RobotDescription,
    terrains: list[tuple[str, Terrain]],
    *,
    physics_dt: float = 0.001,
    seed: int = 0,
    robot_params: RobotParams | None = None,
    sensors: list[tuple[str, Any]] | None = None,
) -> World:
    """Compile ``robot`` on ``terrains`` into a :class:`World`.

    The robot spawns at ``robot_params.base_position`` (default the origin) with its base
    ``base_height`` (default ``nominal_base_height``) above the ground there, in pose
    ``initial_pose``, facing ``base_yaw``.
    """
    robot_params = robot_params or RobotParams()
    spec = load_robot_spec(robot)
    spec.option.timestep = physics_dt
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    _configure_pd_actuators(spec, robot)
    _add_scene(spec, robot)
    rng = np.random.default_rng(seed)
    for i, (name, terrain) in enumerate(terrains):
        terrain.add_to(spec, rng, prefix=f"terrain{i}_{name}_")
    for sensor_id, sensor in sensors or []:  # cameras and sites, each sensor with its own RNG stream
        import zlib

        sensor.attach(
            spec, robot, np.random.default_rng(np.random.SeedSequence([seed, zlib.crc32(sensor_id.encode())]))
        )
    try:
        model = spec.compile()
    except Exception as exc:
        raise RobotModelError(
            f"the world does not compile: {str(exc).strip()}",
            where=f"robot '{robot.name}' with terrain {[n for n, _ in terrains]}",
        ) from None
    indices = _indices(model, robot)
    terrain_of_geom = np.full(model.ngeom, -1, dtype=np.intp)
    for g in range(model.ngeom):
        name = model.geom(g).name
        if name.startswith("terrain") and "_" in name:
            head = name.split("_", 1)[0][len("terrain") :]
            if head.isdigit():
                terrain_of_geom[g] = int(head)
    world = World(model, robot, indices, list(terrains), np.zeros(model.nq), spec, terrain_of_geom)
    world.initial_qpos = initial_qpos(world, robot_params)
    return world


def initial_qpos(world: World, params: RobotParams) -> np.ndarray:
    """qpos (nq,) with the base placed over the terrain and the joints in ``params.initial_pose``."""
    model, robot, idx = world.model, world.robot, world.indices
    qpos = model.qpos0.copy()
    x, y = params.base_position or (0.0, 0.0)
    height = params.base_height if params.base_height is not None else robot.nominal_base_height
    qpos[idx.base_qpos : idx.base_qpos + 3] = [x, y, world.ground_height(x, y) + height]
    yaw = params.base_yaw
    qpos[idx.base_qpos + 3 : idx.base_qpos + 7] = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
    qpos[idx.joint_qpos] = robot.pose(params.initial_pose)
    return qpos
