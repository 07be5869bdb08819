"""A batch of B legged velocity-tracking environments sharing one compiled MuJoCo model.

Each step: the actions a (B, n) in [-1, 1] become PD targets ``q_target = q_default + s a``; MuJoCo
applies ``tau = Kp (q_target - q) - Kd qdot`` at every physics step (the world builder's PD servo
actuators), ``decimation`` physics steps per action, one ``mj_step`` call per environment. The state
is gathered into (B, ...) arrays, and everything after that (observations, the reward table, the
reward machine, terminations) is vectorised numpy over the batch: the Python cost per environment
and step is a handful of array copies.

Terminations: a forbidden contact (any robot geom other than a foot touching anything: a calf, a
thigh or the body) or, with ``terminate_on_fall``, robot.toml's fall thresholds; both pay the
``terminal`` term. Truncation at ``episode_s``. No auto-reset here: the Gymnasium env and the
vectorised env decide when to reset.
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np
from gaitstack import (
    GaitstackError,
    JointCommand,
    PDServo,
    RobotDescription,
    build_world,
    get_registry,
    quat_to_rpy,
    wrap_angle,
)
from gaitstack_rewards.reward_batch import RewardBatch
from gaitstack_rewards.reward_table import RewardTable

from gaitstack_primitives.commands import CommandSchedule
from gaitstack_primitives.domain_randomization import DomainRandomizer
from gaitstack_primitives.env_params import LocomotionEnvParams, RewardMachineRef
from gaitstack_primitives.observation import (
    ObservationSpec,
    build_imitation_observation,
    build_observation,
    height_scan,
    observed_command,
    quat_to_rotation,
    scan_points,
)
from gaitstack_primitives.reference_motion import ReferenceMotion
from gaitstack_primitives.reference_speed_law import scaled_reference, speed_law, stride_mask


def load_machine(ref, robot: RobotDescription, where: str = "env.reward_machine"):
    """The registered reward machine ``ref`` (a name, or a resolved ComponentRef); its propositions
    must be the robot's feet."""
    if isinstance(ref, str):
        ref = RewardMachineRef.of(ref)
    machine = ref.resolve(where).build()
    name = ref.name
    feet = list(robot.foot_names)
    if list(machine.propositions) != feet:
        raise GaitstackError(
            f"reward machine '{name}' is over propositions {list(machine.propositions)}, robot "
            f"'{robot.name}' has feet {feet}",
            where=where,
            fix="Use a machine written for this robot's feet (same names, robot.toml order)",
        )
    return machine


class LocomotionBatch:
    rollout_stats: tuple[str, ...] = ()  # info keys (B,) whose means per step the trainer logs (a subclass's)

    def __init__(self, params: LocomotionEnvParams, num_envs: int = 1, seed: int = 0) -> None:
        from gaitstack_reward_machines.reward_machine import VectorRewardMachine

        self.p, self.num_envs = params, num_envs
        registry = get_registry()
        robot = RobotDescription.from_folder(registry.get("robots", params.robot, where="env.robot").folder)
        terrains = []
        for i, ref in enumerate(params.terrain):
            terrains.append((ref.name, ref.resolve(f"env.terrain[{i}]").build()))
        self.world = world = build_world(robot, terrains, physics_dt=params.physics_dt, seed=seed)
        self.robot, self.model = robot, world.model
        self.flat = all(name == "flat" for name, _ in terrains)
        self.datas = [world.make_data() for _ in range(num_envs)]
        self._views = [(d.qpos, d.qvel, d.actuator_force, d.site_xpos) for d in self.datas]
        ix = world.indices
        self.ix, self.n = ix, robot.n_joints
        self.q_default = robot.pose("default")
        kp = robot.per_joint(params.kp, "env.kp") if params.kp is not None else robot.kp
        kd = robot.per_joint(params.kd, "env.kd") if params.kd is not None else robot.kd
        if np.any(kd < 0):
            raise GaitstackError("the environment's PD needs kd >= 0 on every joint", where="env.kd")
        if np.any(kp <= 0):
            raise GaitstackError("the environment's PD needs kp > 0 on every joint", where="env.kp")
        # gains are constant: set them once; then ctrl = q_target (see gaitstack.sim.command_applier)
        PDServo(world).apply(self.datas[0], JointCommand(self.q_default, np.zeros(self.n), kp, kd, np.zeros(self.n)))
        self.kp, self.kd = kp, kd
        self.rewards = RewardTable.from_config(params.rewards, where="env.rewards")
        self.machine = load_machine(params.reward_machine, robot) if params.reward_machine else None
        self.vrm = (
            VectorRewardMachine(
                self.machine,
                num_envs,
                min_dwell=params.min_dwell,
                mode=params.machine_mode,
                bonus=params.machine_bonus,
                gamma=params.gamma,
            )
            if self.machine
            else None
        )
        self.control_dt = params.physics_dt * params.decimation  # = params.control_dt, on the physics grid
        self.reference = self._load_reference(params.reference) if params.reference else None
        self._blend_pair = None  # (from, to) of a reference curriculum (imitation.blend_from)
        self.blend_weight = 1.0
        if self.reference is not None and params.imitation.blend_from:
            start = self._load_reference(params.imitation.blend_from, where="env.imitation.blend_from")
            self._blend_pair = (start, self.reference)  # at w = 1 until set_blend(0) once the clocks exist (below)
        self._q_mean = self.reference.q.mean(axis=0) if self.reference is not None else None  # (n,)
        self._unit_corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
        self._stride_mask = stride_mask(self.robot.joint_names, params.imitation.stride_joints)  # (n,)
        if params.observation == "imitation" and self.reference is None:
            raise GaitstackError(
                "the 'imitation' observation carries the reference phase and needs a reference",
                where="env.observation",
                fix="Set env.reference, or use the 'locomotion' layout",
            )
        self.action_dim = self._action_size()
        scan = params.height_scan
        if scan is not None and params.observation != "locomotion":
            raise GaitstackError(
                "a height scan is a block of the 'locomotion' observation layout",
                where="env.height_scan",
                fix="Drop env.height_scan, or use observation = 'locomotion'",
            )
        self._scan_points = scan_points(scan.x_range, scan.y_range, scan.spacing) if scan is not None else None
        self.obs_spec = ObservationSpec(
            self.n,
            len(self.machine.states) if self.machine else 0,
            self.reference is not None,
            params.observation,
            action_dim=self.action_dim,
            extra=self._extra_observation_blocks(),
            height_scan=len(self._scan_points) if self._scan_points is not None else 0,
            quat_frame=params.base_quat_frame,
        )
        # after the PD gains are in the model: a randomised batch copies it per environment
        self.randomizer = DomainRandomizer(params.randomization, self.model, num_envs, self.obs_spec.blocks)
        ngeom = self.model.ngeom
        self.foot_of_geom = np.full(ngeom, -1)
        self.foot_of_geom[ix.foot_geoms] = np.arange(len(ix.foot_geoms))
        self.forbidden_geom = np.zeros(ngeom, bool)
        self.forbidden_geom[ix.robot_geoms] = True
        self.forbidden_geom[ix.foot_geoms] = False
        self.hip_index = np.array(
            [i for i, name in enumerate(robot.joint_names) if any(name.endswith(s) for s in params.hip_joints)],
            dtype=int,
        )
        self.max_steps = int(round(params.episode_s / self.control_dt))
        self.commands = CommandSchedule(params.commands, num_envs)
        self.rng = np.random.default_rng(seed)
        fall = robot.config.fall
        self.min_height, self.cos_max_tilt = fall.min_base_height, math.cos(fall.max_tilt)
        B, n, f = num_envs, self.n, len(ix.foot_sites)
        self.qpos = np.zeros((B, self.model.nq))
        self.qvel = np.zeros((B, self.model.nv))
        self.tau = np.zeros((B, n))
        self._force = np.zeros((B, self.model.nu))
        self._sites = np.zeros((B, self.model.nsite, 3))
        self._all = np.arange(B)
        self.feet = np.zeros((B, f, 3))
        self.feet_prev = np.zeros((B, f, 3))
        self.contact = np.zeros((B, f), bool)
        self.forbidden = np.zeros(B, bool)
        self.a1 = np.zeros((B, self.action_dim))
        self.a2 = np.zeros((B, self.action_dim))
        self.steps = np.zeros(B, dtype=np.int64)
        self.heading = np.zeros(B)  # commanded heading psi_d [rad]
        self.yaw_error = np.zeros(B)  # psi_d - psi after the last step [rad]
        self.command = np.zeros((B, 3))
        self.phase_s = np.zeros(B)  # time into the reference cycle [s]
        if self._blend_pair is not None:
            self.set_blend(0.0)
        self.q_prev = np.zeros((B, n))  # joint positions before the last step (imitation shaping)
        self.grid = self._curriculum_grid(terrains)
        self.level = np.zeros(B, dtype=np.int64)  # terrain level (curriculum)
        self.terrain_type = np.arange(B) % len(self.grid.params.types) if self.grid else np.zeros(B, dtype=np.int64)
        self.spawn_xy = np.zeros((B, 2))  # where the episode started [m]
        self.commanded_m = np.zeros(B)  # distance the episode's commands asked for so far [m]
        if self.grid is not None:
            self.level[:] = self.rng.integers(
                0, min(params.curriculum.start_level_max, self.grid.params.levels - 1) + 1, B
            )
        self._first_level = self.level.copy()

    # -- what a subclass changes: the action's size and meaning, extra observation blocks ------------
    def _action_size(self) -> int:
        """Size of the action vector: one PD target offset per joint."""
        return self.n

    def _extra_observation_blocks(self) -> tuple[tuple[str, int], ...]:
        """(name, size) blocks a subclass appends to the observation (its ``observe`` appends them)."""
        return ()

    def _actuator_targets(self, a: np.ndarray, base: np.ndarray) -> np.ndarray:
        """(B, n) actuator ctrl of actions a (B, action_dim) in [-1, 1] about the pose ``base`` (B, n) or
        (n,): the PD target ``base + action_scale a``. With the world's PD servo actuators a ctrl c gives
        ``tau = kp (c - q) - kd qdot``, so a subclass adds a feed-forward torque as ``tau_ff / kp``."""
        return base + self.p.action_scale * a

    # -- helpers -----------------------------------------------------------------------------
    def _curriculum_grid(self, terrains):
        """The curriculum-grid terrain of a curriculum (None without one); a curriculum needs it."""
        grids = [t for name, t in terrains if name == "curriculum-grid"]
        if self.p.curriculum is None:
            return None
        if len(grids) != 1:
            raise GaitstackError(
                f"a terrain curriculum needs one curriculum-grid terrain, env.terrain has {len(grids)}",
                where="env.curriculum",
                fix='Add { name = "curriculum-grid" } to env.terrain, or drop env.curriculum',
            )
        return grids[0]

    def _next_levels(self, index: np.ndarray) -> None:
        """The curriculum's rule (CurriculumParams) for environments ``index`` ending an episode."""
        c, g = self.p.curriculum, self.grid
        ran = index[self.steps[index] > 0]
        if len(ran) == 0:
            return
        walked = np.linalg.norm(self.qpos[ran, self.ix.base_qpos : self.ix.base_qpos + 2] - self.spawn_xy[ran], axis=1)
        up = walked > c.promote * g.params.tile / 2
        # what the whole episode asked for (legged_gym's rule): an episode that ended early, in a fall,
        # is owed the rest of it at its last command (else a robot that falls forward covers what its
        # commands asked so far and is never moved down, and the levels only climb)
        rest = (self.max_steps - self.steps[ran]).clip(0) * self.control_dt
        asked = self.commanded_m[ran] + rest * np.linalg.norm(self.command[ran, :2], axis=1)
        down = ~up & (walked < c.demote * asked)
        level = self.level[ran] + up - down
        top = g.params.levels - 1
        past = level > top
        level[past] = self.rng.integers(0, top + 1, int(past.sum()))
        self.level[ran] = np.clip(level, 0, top)

    def set_blend(self, w: float, rescale_phase: bool = True) -> None:
        """Put the reference curriculum at weight w in [0, 1] (0: ``imitation.blend_from``, 1: ``reference``);
        episodes under way go on with the new cycle, at the same phase of it (their clocks scaled by the ratio of
        the periods; ``rescale_phase = False`` for clocks restored from a state saved at weight w). Without a
        curriculum only w = 1 exists. The same weight again (every rollout asks) changes nothing and costs nothing."""
        w = float(np.clip(w, 0.0, 1.0))
        if self._blend_pair is None or w == self.blend_weight:
            return
        self.blend_weight = w
        start, target = self._blend_pair
        period = self.reference.period_s
        self.reference = start.blended(target, self.blend_weight)
        if 0.0 < self.blend_weight < 1.0:
            self.reference = self.reference.out_of_the_floor(
                self.model, self.ix.joint_qpos, self.ix.base_qpos, self.ix.foot_sites
            )
        self._q_mean = self.reference.q.mean(axis=0)
        if rescale_phase:
            self.phase_s *= self.reference.period_s / period  # the same cycle phase in a longer or shorter cycle
        if self.p.imitation.blend_commands:  # forward-speed commands at the blended reference's pace
            self.commands.vx_scale = self.reference.speed / target.speed

    def _load_reference(self, value: str, where: str = "env.reference") -> ReferenceMotion:
        """The reference named by ``env.reference``: a path, or a bare name for the robot folder's
        ``references/<name>.npz``."""
        from pathlib import Path

        path = Path(value)
        if path.suffix == "" and len(path.parts) == 1:
            folder = self.robot.folder / "references"
            path = folder / f"{value}.npz"
            if not path.is_file():
                have = sorted(f.stem for f in folder.glob("*.npz")) if folder.is_dir() else []
                raise GaitstackError(
                    f"robot '{self.robot.name}' has no reference motion '{value}'",
                    where=where,
                    choices=have,
                    fix="Name one of them, or a .npz path made by `gaitstack retarget`",
                )
        ix = self.ix
        return ReferenceMotion.from_file(
            path,
            self.model,
            self.robot.name,
            list(self.robot.joint_names),
            ix.joint_qpos,
            ix.base_qpos,
            ix.foot_sites,
            self.control_dt,
            self.p.imitation.contact_height,
            where=where,
        )

    def _gather(self, i: int, d: mujoco.MjData) -> None:
        """Copy one environment's state into the batch arrays (reset path)."""
        self._copy(i, d)
        self._contacts([d.contact.geom], np.array([i]))

    def _copy(self, i: int, d: mujoco.MjData) -> None:
        qpos, qvel, force, sites = self._views[i]  # views made once: MjData's buffers do not move
        self.qpos[i] = qpos
        self.qvel[i] = qvel
        self._force[i] = force
        self._sites[i] = sites

    def _contacts(self, geoms: list[np.ndarray], envs: np.ndarray) -> None:
        """Foot contacts and forbidden contacts of the environments ``envs`` from their contact
        geom pairs (ncon_e, 2), all at once; also finishes tau and foot positions."""
        self.tau[envs] = self._force[envs][:, self.ix.actuators]
        self.feet[envs] = self._sites[envs][:, self.ix.foot_sites]
        self.contact[envs] = False
        self.forbidden[envs] = False
        counts = np.fromiter((len(g) for g in geoms), dtype=np.int64, count=len(geoms))
        if counts.sum() == 0:
            return
        pairs = np.concatenate(geoms)  # (M, 2)
        owner = np.repeat(envs, counts)  # (M,)
        foot = self.foot_of_geom[pairs]  # (M, 2), -1 where not a foot
        hit = foot >= 0
        self.contact[np.broadcast_to(owner[:, None], foot.shape)[hit], foot[hit]] = True
        self.forbidden[owner[self.forbidden_geom[pairs].any(axis=1)]] = True

    def _base_height(self) -> np.ndarray:
        z = self.qpos[:, self.ix.base_qpos + 2]
        if self.flat:
            return z
        xy = self.qpos[:, self.ix.base_qpos : self.ix.base_qpos + 2]
        return z - self.world.ground_heights(xy[:, 0], xy[:, 1])

    def _phase(self) -> np.ndarray:
        return self.reference.phase_angle(self.phase_s)

    def _phase_rate(self) -> np.ndarray:
        """(B,) reference cycles per cycle period: the cadence law (reference_speed_law.py)."""
        im = self.p.imitation
        return speed_law(self.command[:, 0], self.reference.speed, im.cadence_exponent, im.rate_range)

    def _stride(self) -> np.ndarray:
        """(B,) stride factor of the reference for each environment's command (reference_speed_law.py)."""
        im = self.p.imitation
        return speed_law(self.command[:, 0], self.reference.speed, im.stride_exponent, im.stride_range)

    def _ref_q(self, k: np.ndarray, stride: np.ndarray) -> np.ndarray:
        """(B, n) reference joint positions at samples k (B,) with each environment's stride (B,):
        ``q_mean + stride (q[k] - q_mean)``; the clip's own where stride is 1."""
        q = self.reference.q[k]
        if self.p.imitation.stride_exponent == 0.0:
            return q
        return scaled_reference(q, self._q_mean, stride[:, None], self._stride_mask)

    def _ref_index(self, ahead_s: float | np.ndarray = 0.0) -> np.ndarray:
        return self.reference.index(self.phase_s + ahead_s)

    def observe(self, rot: np.ndarray | None = None) -> np.ndarray:
        ix = self.ix
        if self.obs_spec.layout == "imitation":
            return build_imitation_observation(
                self.qpos[:, ix.joint_qpos],
                self.q_default,
                self.qvel[:, ix.joint_dof],
                self.qvel[:, ix.base_dof + 3 : ix.base_dof + 6],
                self.qpos[:, ix.base_qpos + 3 : ix.base_qpos + 7],
                self.a1,
                observed_command(self.command, self.yaw_error, self.p.heading_gain, self.p.heading_rate_limit),
                self._phase(),
                heading_frame=self.p.base_quat_frame == "heading",
            )
        if rot is None:
            rot = quat_to_rotation(self.qpos[:, ix.base_qpos + 3 : ix.base_qpos + 7])
        return build_observation(
            self.obs_spec,
            self.qpos[:, ix.joint_qpos],
            self.q_default,
            self.qvel[:, ix.joint_dof],
            self._base_height(),
            rot,
            self.qvel[:, ix.base_dof : ix.base_dof + 3],
            self.qvel[:, ix.base_dof + 3 : ix.base_dof + 6],
            self.a1,
            self.a2,
            observed_command(self.command, self.yaw_error, self.p.heading_gain, self.p.heading_rate_limit),
            self.vrm.observation() if self.vrm else None,
            self._phase() if self.reference is not None else None,
            self._height_scan(rot) if self._scan_points is not None else None,
        )

    def _height_scan(self, rot: np.ndarray) -> np.ndarray:
        """(B, P) the privileged height scan (observation.height_scan) at the bases' positions and headings (the yaw
        of their rotations rot (B, 3, 3))."""
        yaw = np.arctan2(rot[:, 1, 0], rot[:, 0, 0])
        return height_scan(self.world, self.qpos[:, self.ix.base_qpos : self.ix.base_qpos + 3], yaw, self._scan_points)

    # -- episode -------------------------------------------------------------------------------
    def rewind(self, seed: int) -> None:
        """Start over as if built with ``seed``: the generator re-seeded, the curriculum back at its first
        levels and no episode under way (so the next reset moves no level). Evaluations rewind their
        environments before each run, so that every evaluation starts from the same states."""
        self.rng = np.random.default_rng(seed)
        self.level[:] = self._first_level
        self.steps[:] = 0

    def reset(self, mask: np.ndarray | None = None) -> np.ndarray:
        """Reset the environments where mask (B,) is True (all by default); returns every observation."""
        mask = np.ones(self.num_envs, bool) if mask is None else np.asarray(mask, bool)
        index = np.flatnonzero(mask)
        ix = self.ix
        ref = self.reference
        if ref is not None:
            rsi = self.rng.random(len(index)) < self.p.imitation.reference_init
            self.phase_s[index] = np.where(rsi, self.rng.uniform(0.0, ref.period_s, len(index)), 0.0)
        stride = rate = np.ones(self.num_envs)
        command_first = ref is not None and (
            self.p.imitation.stride_exponent != 0.0 or self.p.imitation.cadence_exponent != 0.0
        )
        if command_first:
            # the first command sets the starting cadence and stride: drawn before the states (only with
            # a speed law, so that the random stream of the other references stays as it was)
            self.commands.reset(index, self.rng)
            self.command[index] = self.commands.at(np.zeros(self.num_envs))[index]
            stride, rate = self._stride(), self._phase_rate()
        self.randomizer.reset(index, self.rng, ix.base_body, ix.actuators)
        self.randomizer.clear_delay(index)
        if self.grid is not None:
            self._next_levels(index)
            jitter = self.rng.uniform(-1.0, 1.0, (len(index), 2)) * self.p.curriculum.spawn_jitter
            for j, i in enumerate(index):
                self.spawn_xy[i] = np.add(
                    self.grid.spawn_point(int(self.level[i]), int(self.terrain_type[i])), jitter[j]
                )
            self.commanded_m[index] = 0.0
        for j, i in enumerate(index):
            d = self.datas[i]
            mujoco.mj_resetData(self.model, d)
            d.qpos[:] = self.world.initial_qpos
            if self.grid is not None:  # on the tile's platform, at the initial height above its ground
                x, y = self.spawn_xy[i]
                d.qpos[ix.base_qpos : ix.base_qpos + 2] = (x, y)
                d.qpos[ix.base_qpos + 2] += self.world.ground_height(float(x), float(y))
            if ref is not None and rsi[j]:
                self._reference_state(d, int(ref.index(self.phase_s[i : i + 1])[0]), float(stride[i]), float(rate[i]))
            d.qpos[ix.joint_qpos] += self.rng.normal(0.0, self.p.init_noise, self.n)
            d.ctrl[ix.actuators] = (
                d.qpos[ix.joint_qpos] if ref is not None and self.p.imitation.residual else self.q_default
            )
            mujoco.mj_forward(self.randomizer.step_models[i], d)
            self._gather(i, d)
        self.feet_prev[index] = self.feet[index]
        self.a1[index] = 0.0
        self.a2[index] = 0.0
        self.steps[index] = 0
        self.yaw_error[index] = 0.0
        self.heading[index] = quat_to_rpy(self.qpos[index][:, ix.base_qpos + 3 : ix.base_qpos + 7])[:, 2]
        if not command_first:
            self.commands.reset(index, self.rng)
            self.command[index] = self.commands.at(np.zeros(self.num_envs))[index]
        if self.vrm is not None:
            self.vrm.reset(mask)
        return self.randomizer.noisy(self.observe(), self.rng)

    def _reference_state(self, d: mujoco.MjData, k: int, stride: float = 1.0, rate: float = 1.0) -> None:
        """Put one environment in the reference's state at sample k (reference state initialisation):
        joints (their excursions scaled by ``stride``), pelvis height and orientation, at the world
        origin, and the velocities of the reference as the speed laws play it at ``rate`` clip cycles per
        cycle: the root's forward velocity times ``rate * stride`` (the commanded speed), its sideways,
        vertical and angular velocities times ``rate``, the joints' times ``rate`` and their stride factor."""
        ref, ix = self.reference, self.ix
        ground = self.world.ground_height(float(d.qpos[ix.base_qpos]), float(d.qpos[ix.base_qpos + 1]))
        d.qpos[ix.base_qpos + 2] = ground + ref.root_height[k]
        d.qpos[ix.base_qpos + 3 : ix.base_qpos + 7] = ref.root_quat[k]
        # heading frame = world at reset: forward (x) at the commanded speed, the sway and bob at the cadence
        d.qvel[ix.base_dof : ix.base_dof + 3] = rate * np.array([stride, 1.0, 1.0]) * ref.root_lin_vel[k]
        d.qvel[ix.base_dof + 3 : ix.base_dof + 6] = rate * ref.root_ang_vel[k]
        d.qpos[ix.joint_qpos] = ref.q[k]
        d.qvel[ix.joint_dof] = rate * ref.qd[k]
        if stride != 1.0:
            # a shorter stride with the clip's pelvis height puts the stance foot under the floor (the
            # legs stand more upright): lift the body by how much lower the feet reach than the clip's
            clip_low = self._lowest_foot_point(d)
            d.qpos[ix.joint_qpos] = scaled_reference(ref.q[k], self._q_mean, stride, self._stride_mask)
            d.qvel[ix.joint_dof] = rate * (1.0 + (stride - 1.0) * self._stride_mask) * ref.qd[k]  # its derivative
            d.qpos[ix.base_qpos + 2] += clip_low - self._lowest_foot_point(d)

    def _lowest_foot_point(self, d: mujoco.MjData) -> float:
        """The lowest corner of the feet's bounding boxes [m] at ``d``'s configuration."""
        mujoco.mj_kinematics(self.model, d)
        low = np.inf
        for g in self.ix.foot_geoms:
            centre, half = self.model.geom_aabb[g, :3], self.model.geom_aabb[g, 3:]
            corners = centre + half * self._unit_corners  # (8, 3) in the geom frame
            z = d.geom_xpos[g, 2] + corners @ d.geom_xmat[g].reshape(3, 3)[2]
            low = min(low, float(z.min()))
        return low

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Advance every environment one control period with actions (B, n); returns (obs (B, D),
        reward (B,), terminated (B,), truncated (B,), info) with info['terms'] the weighted reward
        terms (B,) each, info['foot_contact'] (B, f)."""
        a = np.clip(np.asarray(actions, dtype=float).reshape(self.num_envs, self.action_dim), -1.0, 1.0)
        ref = self.reference
        if ref is not None:
            self.q_prev[:] = self.qpos[:, self.ix.joint_qpos]
            k_prev = self._ref_index()
            self.phase_s += self.control_dt * self._phase_rate()
            k_now = self._ref_index()
            stride = self._stride()
            q_ref = self._ref_q(k_now, stride)
        base = q_ref if ref is not None and self.p.imitation.residual else self.q_default
        target = self._actuator_targets(self.randomizer.delayed(a), base)
        act, nsub = self.ix.actuators, self.p.decimation
        self.randomizer.push(self.datas, self.ix.base_dof, self.control_dt, self.rng)
        geoms = []
        for i, (d, model) in enumerate(zip(self.datas, self.randomizer.step_models)):
            d.ctrl[act] = target[i]
            mujoco.mj_step(model, d, nsub)
            self._copy(i, d)
            geoms.append(d.contact.geom)
        self._contacts(geoms, self._all)
        self.steps += 1
        ix = self.ix
        quat = self.qpos[:, ix.base_qpos + 3 : ix.base_qpos + 7]
        rot = quat_to_rotation(quat)
        up_z = rot[:, 2, 2]
        height = self._base_height()
        fallen = (up_z < self.cos_max_tilt) | (height < self.min_height)
        forbidden = self.forbidden | (fallen if self.p.terminate_on_fall else False)
        rpy = quat_to_rpy(quat)
        # the command the policy acted on (its yaw rate with the heading correction of the error before this step)
        held = observed_command(self.command, self.yaw_error, self.p.heading_gain, self.p.heading_rate_limit)
        self.heading += self.command[:, 2] * self.control_dt
        self.commanded_m += np.linalg.norm(self.command[:, :2], axis=1) * self.control_dt
        self.yaw_error = wrap_angle(self.heading - rpy[:, 2])
        lin_body = np.einsum("bji,bj->bi", rot, self.qvel[:, ix.base_dof : ix.base_dof + 3])
        foot_vel = (self.feet - self.feet_prev) / self.control_dt
        q = self.qpos[:, ix.joint_qpos]
        batch = RewardBatch(
            command=self.command,
            held_command=held,
            base_lin_vel=lin_body,
            base_ang_vel=self.qvel[:, ix.base_dof + 3 : ix.base_dof + 6],
            yaw_error=self.yaw_error,
            rpy=rpy,
            tau=self.tau,
            q=q,
            q_init=np.broadcast_to(self.q_default, q.shape),
            qd=self.qvel[:, ix.joint_dof],
            hip_index=self.hip_index,
            foot_contact=self.contact,
            foot_pos=self.feet,
            foot_vel=foot_vel,
            action=a,
            action_prev=self.a1,
            action_prev2=self.a2,
            forbidden_contact=forbidden,
            groups=self._groups(),
        )
        if ref is not None:
            batch.q_ref, batch.q_prev, batch.q_ref_prev = q_ref, self.q_prev, self._ref_q(k_prev, stride)
            batch.contact_ref = ref.foot_contact[k_now]
            rate = self._phase_rate()
            batch.base_lin_vel_ref = ref.root_lin_vel[k_now] * (rate * stride)[:, None]
            if self.p.imitation.max_joint_error is not None:
                rms = np.sqrt(np.mean((q - q_ref) ** 2, axis=1))
                forbidden = forbidden | (rms > self.p.imitation.max_joint_error)
                batch.forbidden_contact = forbidden
        reward, terms = self.rewards(batch)
        if self.vrm is not None:
            machine_reward, _ = self.vrm.step(self.contact)
            if self.p.machine_gate is not None:
                err = self.command[:, :2] - lin_body[:, :2]
                machine_reward = machine_reward * np.exp(-np.sum(err * err, axis=1) / self.p.machine_gate**2)
            if self.p.machine_gate_yaw is not None:  # the yaw rate the policy was shown (with heading hold)
                yaw_err = held[:, 2] - self.qvel[:, ix.base_dof + 5]
                machine_reward = machine_reward * np.exp(-(yaw_err * yaw_err) / self.p.machine_gate_yaw**2)
            terms["reward_machine"] = machine_reward
            reward = reward + machine_reward
        self.a2, self.a1 = self.a1, a
        self.feet_prev[:] = self.feet
        truncated = self.steps >= self.max_steps
        self.command = self.commands.at(self.steps * self.control_dt)
        obs = self.randomizer.noisy(self.observe(rot), self.rng)
        info = {
            "terms": terms,
            "foot_contact": self.contact.copy(),
            "fallen": fallen,
            "forbidden": self.forbidden.copy(),
            "base_lin_vel": lin_body,
            "base_ang_vel": self.qvel[:, ix.base_dof + 3 : ix.base_dof + 6].copy(),  # body frame [rad/s]
            "terrain_level": self.level,
        }
        return obs, reward.astype(np.float32), forbidden.copy(), truncated & ~forbidden, info

    # -- exact resume ---------------------------------------------------------------------------
    _STATE_ARRAYS = (
        "qpos",
        "qvel",
        "tau",
        "_force",
        "_sites",
        "feet",
        "feet_prev",
        "contact",
        "forbidden",
        "a1",
        "a2",
        "steps",
        "heading",
        "yaw_error",
        "command",
        "phase_s",
        "q_prev",
        "level",
        "spawn_xy",
        "commanded_m",
    )
    _PHYSICS_STATE = mujoco.mjtState.mjSTATE_INTEGRATION

    def get_state(self) -> dict[str, np.ndarray]:
        """Everything that decides the next steps, as arrays (no pickle): every environment's MuJoCo
        integration state (warm start included, so a restored batch steps bit-identically), the
        batch's own arrays, the command schedule, the reward machine's state and the RNG."""
        size = mujoco.mj_stateSize(self.model, self._PHYSICS_STATE)
        physics = np.empty((self.num_envs, size))
        for i, d in enumerate(self.datas):
            mujoco.mj_getState(self.model, d, physics[i], self._PHYSICS_STATE)
        out = {f"batch/{name}": np.array(getattr(self, name)) for name in self._STATE_ARRAYS}
        out["batch/physics"] = physics
        out["batch/command_table"] = self.commands.table.copy()
        out.update(self.randomizer.get_state())
        if self.vrm is not None:
            out["batch/machine_state"] = self.vrm.s.state.copy()
            out["batch/machine_dwell"] = self.vrm.s.dwell.copy()
        return out

    def set_state(self, state: dict[str, np.ndarray]) -> None:
        """Restore :meth:`get_state`'s arrays into this batch (same robot, size and settings)."""
        physics = state["batch/physics"]
        if physics.shape != (self.num_envs, mujoco.mj_stateSize(self.model, self._PHYSICS_STATE)):
            raise GaitstackError(
                f"saved environment state has shape {physics.shape}, this batch of "
                f"{self.num_envs} needs {(self.num_envs, mujoco.mj_stateSize(self.model, self._PHYSICS_STATE))}",
                where="training state",
                fix="Resume with the manifest (n_envs, robot) that saved it",
            )
        for i, d in enumerate(self.datas):
            mujoco.mj_setState(self.model, d, physics[i], self._PHYSICS_STATE)
        for name in self._STATE_ARRAYS:
            if f"batch/{name}" in state:  # states saved before an array existed keep its fresh value
                getattr(self, name)[...] = state[f"batch/{name}"]
        self.commands.table[...] = state["batch/command_table"]
        self.randomizer.set_state(state, self.ix.base_body, self.ix.actuators)
        if self.vrm is not None and "batch/machine_state" in state:
            self.vrm.s.state[...] = state["batch/machine_state"]
            self.vrm.s.dwell[...] = state["batch/machine_dwell"]

    def _groups(self) -> dict[str, np.ndarray]:
        if not hasattr(self, "_group_cols"):
            cols = {g: self.robot.group_indices(g) for g in self.robot.config.joint_groups}
            # the imitation potential weighs "legs", "arms" and "waist": unions of the robot's
            # per-side groups named <side>_leg / <side>_arm where the robot has no such group itself
            for union, suffix in (("legs", "_leg"), ("arms", "_arm")):
                members = [c for g, c in cols.items() if g.endswith(suffix)]
                if union not in cols and members:
                    cols[union] = np.concatenate(members)
            self._group_cols = cols
        return self._group_cols
