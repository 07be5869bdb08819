"""Parameters of the trajectory data set (task ``tvae-dataset``), with units and the ranges drawn from."""

from __future__ import annotations

from gaitstack import Params
from pydantic import Field, model_validator

Range = tuple[float, float]


class GaitRanges(Params):
    """What one gait's trajectories are drawn from (uniform in each range)."""

    speed: Range = Field(description="commanded forward speed [m/s]")
    period: Range = Field(description="gait cycle [s]")
    duty: Range = Field(description="stance share of a cycle per foot")
    q_weights: tuple[float, float, float, float, float, float] = Field(
        description="state weights Q on (x, z, theta, xdot, zdot, thetadot) [per m^2, rad^2, (m/s)^2, (rad/s)^2]"
    )

    @model_validator(mode="after")
    def _ordered(self) -> GaitRanges:
        for name in ("speed", "period", "duty"):
            lo, hi = getattr(self, name)
            if lo > hi:
                raise ValueError(f"{name} range ({lo}, {hi}) is reversed: give (low, high)")
        if not (0.0 < self.duty[0] and self.duty[1] < 1.0):
            raise ValueError(f"duty range {self.duty} must lie inside (0, 1)")
        if self.period[0] <= 0.0:
            raise ValueError(f"period range {self.period} must be positive")
        return self


def _trot() -> GaitRanges:
    # shared/notes/tvae.md's trot weights
    return GaitRanges(speed=(-0.5, 1.2), period=(0.30, 0.50), duty=(0.45, 0.60), q_weights=(50, 20, 50, 50, 1, 1))


def _bound() -> GaitRanges:
    # the notes' bound weights (100, 10, 50, 100, 1, 1) let a1's height sag 15 cm within 0.2 s (its front or
    # hind pair alone cannot hold the weight without pitching the body): height weighted up, pitch down
    return GaitRanges(speed=(0.5, 2.0), period=(0.25, 0.40), duty=(0.35, 0.50), q_weights=(100, 50, 10, 100, 1, 1))


class TrajectoryDatasetParams(Params):
    trot_trajectories: int = Field(2000, ge=0, description="trot trajectories (the paper: 90 000)")
    bound_trajectories: int = Field(2000, ge=0, description="bound trajectories (the paper: 90 000)")
    duration: float = Field(1.0, gt=0.0, le=10.0, description="length of one trajectory [s]")
    dt: float = Field(0.02, gt=0.0, le=0.1, description="trajectory-optimisation step [s] (50 Hz)")
    height: Range = Field((0.25, 0.31), description="CoM height drawn from [m]")
    trot: GaitRanges = Field(default_factory=_trot, description="trot ranges and weights")
    bound: GaitRanges = Field(default_factory=_bound, description="bound ranges and weights")
    initial_noise: tuple[float, float, float, float, float, float] = Field(
        (0.0, 0.01, 0.05, 0.1, 0.1, 0.3),
        description="half-widths of the uniform perturbation of the initial state about the reference "
        "(x [m], z [m], theta [rad], xdot [m/s], zdot [m/s], thetadot [rad/s])",
    )
    r_weights: tuple[float, float] = Field(
        (1e-4, 1e-5), description="force weights R on (u_x, u_z), forces in units of m g (shared/notes/tvae.md)"
    )
    mu: float = Field(0.6, gt=0.0, le=2.0, description="friction coefficient of the force pyramid")
    u_max: float = Field(2.0, gt=0.0, description="largest normal force of one foot [m g]")
    successive_qps: int = Field(4, ge=1, le=20, description="most successive QPs per trajectory")
    tol: float = Field(
        1e-3, gt=0.0, description="successive QPs stop once the bound on the final pitch's defect is below it [rad]"
    )
    clearance: float = Field(0.08, ge=0.0, le=0.3, description="swing foot's highest point above its stance height [m]")
    law_kp: float = Field(
        80.0, ge=0.0, description="the latent policy's torque law: PD stiffness toward law_pose [N m/rad]"
    )
    law_kd: float = Field(2.0, ge=0.0, description="its damping [N m s/rad]")
    law_pose: str = Field("stand", description="robot.toml pose the torque law's PD pulls toward")
    replay: int = Field(
        30,
        ge=0,
        description="trajectories per gait replayed on the robot in MuJoCo (planned torques + PD) to count falls",
    )
    chunk: int = Field(500, ge=1, description="trajectories per chunk file (a killed job resumes at the next chunk)")
    seed: int = Field(0, ge=0, description="random seed (each chunk draws from (seed, chunk index))")

    @model_validator(mode="after")
    def _check(self) -> TrajectoryDatasetParams:
        if self.trot_trajectories + self.bound_trajectories == 0:
            raise ValueError("the data set would be empty: set trot_trajectories or bound_trajectories > 0")
        if self.height[0] > self.height[1] or self.height[0] <= 0.0:
            raise ValueError(f"height range {self.height} must be positive and (low, high)")
        steps = self.duration / self.dt
        if abs(steps - round(steps)) > 1e-6:
            raise ValueError(f"duration {self.duration} s is not a whole number of steps of {self.dt} s")
        return self

    @property
    def horizon(self) -> int:
        return round(self.duration / self.dt)

    @property
    def total(self) -> int:
        return self.trot_trajectories + self.bound_trajectories
