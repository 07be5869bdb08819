"""Parameters of the locomotion environment (:mod:`gaitstack_primitives.locomotion_batch`)."""

from __future__ import annotations

from typing import Any, Literal

from gaitstack import Params, component_ref
from pydantic import Field, field_validator, model_validator

from gaitstack_primitives.domain_randomization import RandomizationParams

# the issue's quadruped velocity-tracking set, with its weights (gaitstack-rewards' defaults)
DEFAULT_REWARDS: dict[str, float] = {
    "lin_vel_xy_tracking": 10.0,
    "yaw": -10.0,
    "ang_vel_z": -0.1,
    "ang_vel_xy": -0.001,
    "torques": -1e-4,
    "joint_pos_deviation": -0.005,
    "joint_vel": -5e-4,
    "hip_deviation": -1.0,
    "foot_slip": -0.1,
    "foot_height": -1.0,
    "action_rate": -0.5,
    "action_smoothness": -0.5,
    "terminal": -200.0,
}


TerrainRef = component_ref("terrains")
RewardMachineRef = component_ref("reward_machines")


class CommandParams(Params):
    """Velocity commands during an episode.

    ``cycle``: segments of ``segment_s`` through standing, forward, lateral, diagonal and back to
    standing, the speeds drawn per episode uniformly from ``vx_range`` / ``vy_range`` (signs
    included). ``uniform``: every segment draws vx from ``vx_range`` and the yaw rate from
    ``yaw_rate_range`` (vy = 0; the humanoid's forward-speed and turn commands). ``fixed``:
    ``fixed`` (vx, vy, yaw rate) all episode. ``plane``: every segment draws vx, vy and the yaw rate
    uniformly from ``vx_range``, ``vy_range`` and ``yaw_rate_range`` as given (signed ranges: commands
    over the whole plane, e.g. vx in [-1, 1.5], vy in [-0.6, 0.6], yaw rate in [-1, 1]), and a segment
    is a standstill (all zero) with probability ``standing_share``."""

    mode: Literal["cycle", "uniform", "fixed", "plane"] = Field("cycle", description="cycle, uniform, fixed or plane")
    standing_share: float = Field(0.1, ge=0, le=1, description="plane: share of segments that command a standstill")
    segment_s: float = Field(4.0, gt=0, description="length of each command segment [s]")
    vx_range: tuple[float, float] = Field((0.3, 1.2), description="forward speed range [m/s]")
    vy_range: tuple[float, float] = Field((0.2, 0.5), description="lateral speed range [m/s] (either sign)")
    yaw_rate_range: tuple[float, float] = Field((0.0, 0.0), description="uniform: yaw-rate range [rad/s]")
    fixed: tuple[float, float, float] = Field((1.0, 0.0, 0.0), description="fixed (vx, vy, yaw rate)")


class ImitationParams(Params):
    """Reference-motion settings (used only with ``reference``).

    Residual actions: ``q_target = q_ref(t + dt) + action_scale * a`` when ``residual`` (the policy
    corrects the reference instead of producing the whole pose). The phase clock advances at
    ``rate = clip((vx_d / v_ref) ** cadence_exponent, *rate_range)`` cycles per reference cycle: a
    slower command slows the cadence (human cadence grows roughly with the square root of speed,
    stride length taking the rest), ``cadence_exponent = 0`` keeps the clip's own. The stride follows
    ``stride = clip((vx_d / v_ref) ** stride_exponent, *stride_range)``: every joint's excursion about
    its cycle mean scales by it, ``q_ref = q_mean + stride (q_clip - q_mean)`` (and the reference root
    velocity by ``rate * stride``), so that with ``cadence_exponent + stride_exponent = 1`` the reference
    walks at the commanded speed instead of asking for the clip's stride at a slower cadence;
    ``stride_exponent = 0`` keeps the clip's stride. Mind that the stride law scales the knees and
    ankles too: on humanoid22's walk at stride 0.76 the swing foot's clearance falls from 12 to 5 cm
    and the stance foot reaches 2-3.5 cm under the floor. ``stride_joints`` limits it to the joints
    that set the stride (e.g. ``["hip_pitch", "shoulder_pitch"]``: clearance kept at 11.5 cm). Time-warping
    the clip to the commanded speed (``cadence_exponent = 1``) is kinematically exact but asks for a
    slow-motion walk, whose long single support a humanoid does not hold (48 of 48 falls at 0.55 m/s)."""

    residual: bool = Field(True, description="PD targets around the reference pose instead of the default pose")
    reference_init: float = Field(
        0.9,
        ge=0,
        le=1,
        description="share of episodes started from the reference "
        "state at a random phase (RSI); the rest start in the default pose at phase 0",
    )
    cadence_exponent: float = Field(0.5, ge=0, description="exponent of the command-to-cadence law")
    rate_range: tuple[float, float] = Field((0.5, 1.5), description="bounds of the phase rate [-]")
    stride_exponent: float = Field(0.0, ge=0, description="exponent of the command-to-stride law")
    stride_range: tuple[float, float] = Field((0.5, 1.2), description="bounds of the stride factor [-]")
    stride_joints: tuple[str, ...] = Field(
        (),
        description="the joints the stride law scales: names or name endings (e.g. 'hip_pitch'); empty: all",
    )
    contact_height: float = Field(
        0.03, gt=0, description="reference foot contact: sole within this of its lowest over the cycle [m]"
    )
    max_joint_error: float | None = Field(
        None,
        gt=0,
        description="early termination when the RMS joint error to the reference exceeds this [rad]; unset: off",
    )
    blend_from: str | None = Field(
        None,
        description="a reference curriculum: the environment's reference starts as this one (a name or .npz: "
        "another derivation of the same clip, mixed sample by sample, or another clip, mixed by cycle phase with "
        "the touch-downs aligned) and moves to ``reference`` linearly over blend_samples from "
        "blend_start; the library's policy is chosen only among evaluations at the full reference",
    )
    blend_start: int = Field(0, ge=0, description="training sample count where the blend begins [samples]")
    blend_samples: int = Field(1, ge=1, description="samples over which blend_from turns into reference")
    blend_gate: float | None = Field(
        None,
        ge=0,
        le=1,
        description="the blend advances only while the last held-out evaluation's fall share is at most this "
        "(needs task.params.evaluation); unset: on schedule from blend_start",
    )
    blend_commands: bool = Field(
        False,
        description="during the blend the drawn forward-speed commands scale with the blended reference's speed, "
        "vx * v_ref(w) / v_ref(1) (a curriculum between clips of other speeds, e.g. walk -> jog); off: as drawn",
    )


class CurriculumParams(Params):
    """A terrain curriculum on a ``curriculum-grid`` terrain (legged_gym's rule): each environment keeps
    a terrain type (environment index modulo the grid's types) and a level; at the end of an episode
    it moves a level up when it walked farther than ``promote`` x half a tile from its start, down when
    it covered less than ``demote`` x the distance its commands asked for over the whole episode (an
    episode cut short by a fall owes the rest at its last command); past the top level it goes
    to a random level. Episodes start on the tile's centre platform, up to ``spawn_jitter`` m off it."""

    start_level_max: int = Field(0, ge=0, description="levels at the start drawn from [0, this]")
    promote: float = Field(1.0, gt=0, description="level up beyond this x half a tile walked [-]")
    demote: float = Field(0.5, ge=0, description="level down below this x the commanded distance [-]")
    spawn_jitter: float = Field(0.5, ge=0, description="start up to this far from the tile centre [m]")


class HeightScanParams(Params):
    """A privileged height scan in the observation (observation.py ``height_scan``): the base's height above
    the terrain at a grid of points about the base, in its heading frame (legged_gym's measured heights). A
    teacher's input; the run-loop controllers read the same world heights."""

    x_range: tuple[float, float] = Field((-0.3, 0.8), description="scan grid along the heading [m]")
    y_range: tuple[float, float] = Field((-0.3, 0.3), description="scan grid across the heading [m]")
    spacing: float = Field(0.1, gt=0.01, description="grid spacing [m]")


class LocomotionEnvParams(Params):
    robot: str = Field("aliengo", description="registered robot")
    terrain: list[TerrainRef] = Field(default_factory=lambda: [TerrainRef.of("flat")], description="terrain features")
    rewards: dict[str, float | dict[str, Any]] = Field(
        default_factory=lambda: dict(DEFAULT_REWARDS), description="reward weight table (gaitstack-rewards terms)"
    )
    reward_machine: RewardMachineRef | None = Field(
        None,
        description="registered reward machine teaching the contact pattern (a name, or {name, params}); unset: none",
    )
    machine_mode: Literal["bonus", "potential"] = Field("bonus", description="transition bonus or potential shaping")
    machine_bonus: float = Field(400.0, description="bonus b per paid transition [-]")
    min_dwell: int = Field(10, ge=0, description="steps in a machine state before a transition pays")
    machine_gate: float | None = Field(
        None,
        gt=0,
        description="if set, the machine's reward is scaled by "
        "exp(-|v_d,xy - v_xy|^2 / gate^2) [m/s]: the pattern pays only while the "
        "command is tracked (unset: no gate, as the issue's default)",
    )
    machine_gate_yaw: float | None = Field(
        None,
        gt=0,
        description="if set, the machine's reward is also scaled by exp(-(omega_d - omega_z)^2 / gate^2) [rad/s], "
        "omega_d the yaw rate the policy is shown (with heading hold: the command plus the heading correction): the "
        "pattern pays only while the robot turns as asked. Without it aliengo's trot, whose pattern bonus is most of "
        "its reward, circled left at 0.3-0.5 rad/s whatever the yaw-rate command (unset: no yaw gate)",
    )
    heading_gain: float = Field(
        0.0,
        ge=0,
        description="heading hold: the observed yaw-rate command is "
        "omega_d + clip(gain * heading error, +-heading_rate_limit) [1/s]; 0: off (the "
        "heading error is then penalised by the yaw term but not observed)",
    )
    heading_rate_limit: float = Field(1.0, gt=0, description="bound of the heading correction [rad/s]")
    gamma: float = Field(0.99, gt=0, le=1, description="discount of potential shaping (match PPO's)")
    reference: str | None = Field(
        None,
        description="reference motion for the imitation terms: a "
        "gaitstack-reference/1 .npz of `gaitstack retarget`, as a path, or a bare name "
        "('walk') for the robot folder's references/<name>.npz; adds the clip phase to "
        "the observation",
    )
    imitation: ImitationParams = Field(
        default_factory=lambda: ImitationParams(),
        description="how the reference drives actions, starts and the phase clock",
    )
    observation: Literal["locomotion", "imitation"] = Field(
        "locomotion",
        description="observation layout (gaitstack_primitives.observation): 'locomotion' (the "
        "quadrupeds') or 'imitation' (the humanoid method's: commands, q, qdot, previous action, base angular "
        "velocity, base quaternion, phase)",
    )
    base_quat_frame: Literal["world", "heading"] = Field(
        "world",
        description="the imitation layout's base quaternion: in the world frame (the method's), or in the heading frame "
        "(yaw removed: a policy that sees its world yaw learns to hold the direction every episode starts in)",
    )
    physics_dt: float = Field(0.005, gt=0, description="physics step [s]")
    control_dt: float = Field(
        0.02,
        gt=0,
        description="control period [s], a whole multiple of physics_dt (the "
        "same spelling as a manifest's [run]); the legacy key `decimation` (physics steps per "
        "action) is read as control_dt = physics_dt x decimation",
    )
    action_scale: float = Field(0.5, gt=0, description="q_target = q_default + action_scale * a [rad], a in [-1, 1]")
    kp: float | list[float] | dict[str, list[float]] | None = Field(
        None,
        description="PD stiffness [N m/rad]: one value, one per joint, or per joint group as in robot.toml; "
        "default robot.toml's",
    )
    kd: float | list[float] | dict[str, list[float]] | None = Field(
        None, description="PD damping [N m s/rad], same forms; default robot.toml's"
    )
    episode_s: float = Field(20.0, gt=0, description="episode length before truncation [s]")
    commands: CommandParams = Field(default_factory=CommandParams, description="velocity commands")
    hip_joints: list[str] = Field(["hip_joint"], description="suffixes of the hip (abduction) joint names")
    init_noise: float = Field(0.05, ge=0, description="std of the initial joint-position noise [rad]")
    terminate_on_fall: bool = Field(True, description="also end an episode on robot.toml's fall thresholds")
    curriculum: CurriculumParams | None = Field(
        None, description="terrain curriculum on a curriculum-grid terrain; unset: every episode starts at the origin"
    )
    height_scan: HeightScanParams | None = Field(
        None, description="privileged height scan in the observation (locomotion layout); unset: none (blind)"
    )
    randomization: RandomizationParams = Field(
        default_factory=RandomizationParams,
        description="domain randomisation: friction, added mass, motor strength, pushes, observation noise, "
        "action latency (gaitstack_primitives.domain_randomization; all off by default)",
    )

    @model_validator(mode="before")
    @classmethod
    def _legacy_decimation(cls, data: Any) -> Any:
        if isinstance(data, dict) and "decimation" in data:
            data = dict(data)
            decimation = data.pop("decimation")
            if "control_dt" in data:
                raise ValueError("give control_dt or the legacy decimation, not both")
            data["control_dt"] = float(data.get("physics_dt", 0.005)) * float(decimation)
        return data

    @model_validator(mode="after")
    def _whole_steps(self) -> LocomotionEnvParams:
        ratio = self.control_dt / self.physics_dt
        if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise ValueError(
                f"control_dt ({self.control_dt} s) must be a whole multiple of physics_dt ({self.physics_dt} s)"
            )
        return self

    @property
    def decimation(self) -> int:
        """Physics steps per control step."""
        return int(round(self.control_dt / self.physics_dt))

    @field_validator("reward_machine", mode="before")
    @classmethod
    def _empty_is_none(cls, value: Any) -> Any:
        return None if value == "" else value
