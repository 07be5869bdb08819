"""One fitness episode of an evolved gait: a fresh simulation, the controller, the fitness.

The world is ``robot`` on flat ground of a chosen lateral friction, or on procedurally generated
waves (``heightfield`` waves along x and y, chosen amplitude and wavelength). Worlds are built once
per (terrain, friction) and reused (:class:`EpisodeRunner` caches them), so a worker that evaluates
many genotypes pays the model compile once.

Reported per episode: fitness (the chosen function of :mod:`gaitstack_rewards.fitness`, with a large
fall penalty), distance along x [m], lateral deviation |y_T - y_0| [m], straightness (x displacement
over the xy path length, 1 = a straight line along +x) and falls.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Literal

import mujoco
import numpy as np
from gaitstack import Params, RobotDescription, World, build_world, component_ref, rollout
from gaitstack_rewards.fitness import (
    distance_minus_deviation,
    distance_over_time,
    orientation_penalized,
)
from pydantic import Field

from gaitstack_evo.ctrnn_gait import CTRNNGait, CTRNNGaitParams

TerrainRef = component_ref("terrains")
FITNESS = ("distance-minus-deviation", "distance-over-time", "orientation-penalized")


class WavesParams(Params):
    amplitude: float = Field(0.01, ge=0, description="amplitude of each sine [m] (surface spans 0..4A)")
    wavelength_x: float = Field(0.6, gt=0, description="wavelength along x [m]")
    wavelength_y: float = Field(0.8, gt=0, description="wavelength along y [m]")


class EpisodeParams(Params):
    duration: float = Field(10.0, gt=0, description="episode length [s]")
    physics_dt: float = Field(0.002, gt=0, description="physics step [s]")
    control_dt: float = Field(0.01, gt=0, description="CTRNN / oscillator update period [s]")
    fitness: Literal["distance-minus-deviation", "distance-over-time", "orientation-penalized"] = Field(
        "distance-minus-deviation", description="fitness function (maximised)"
    )
    w_y: float = Field(1.0, ge=0, description="weight of lateral deviation (or excursion) [-]")
    w_z: float = Field(1.0, ge=0, description="weight of vertical deviation (or excursion) [-]")
    w_velocity_change: float = Field(0.1, ge=0, description="distance-over-time: weight of velocity changes")
    w_orientation: float = Field(1.0, ge=0, description="orientation-penalized: weight of roll^2 + pitch^2")
    fall_penalty: float = Field(-100.0, description="fitness of an episode that falls (large, negative)")


@dataclass(frozen=True)
class Ground:
    """Flat ground of friction mu, or waves of friction mu."""

    friction: float = 1.0
    waves: WavesParams | None = None

    def label(self) -> str:
        if self.waves is None:
            return f"flat mu={self.friction:.2f}"
        w = self.waves
        return f"waves A={w.amplitude * 100:.1f}cm lx={w.wavelength_x}m ly={w.wavelength_y}m mu={self.friction:.2f}"


@dataclass(frozen=True)
class EpisodeResult:
    fitness: float
    distance: float  # x_T - x_0 [m]
    lateral: float  # |y_T - y_0| [m]
    straightness: float  # (x_T - x_0) / xy path length [-]
    fell: bool
    duration: float  # simulated [s]

    def as_dict(self) -> dict:
        return asdict(self)


class EpisodeRunner:
    """Evaluates genotypes of ``ctrnn-oscillator`` on a robot; picklable (worlds are rebuilt lazily)."""

    def __init__(self, robot_folder: str, controller: CTRNNGaitParams, episode: EpisodeParams) -> None:
        self.robot_folder = str(robot_folder)
        self.controller = controller
        self.episode = episode
        self._worlds: dict[Ground, World] = {}

    def __getstate__(self) -> dict:
        return {**self.__dict__, "_worlds": {}}

    def world(self, ground: Ground) -> World:
        if ground not in self._worlds:
            robot = RobotDescription.from_folder(self.robot_folder)
            terrain = [("flat", TerrainRef.of("flat", friction=ground.friction).build())]
            if ground.waves is not None:
                w = ground.waves
                terrain.append(
                    (
                        "heightfield",
                        TerrainRef.of(
                            "heightfield",
                            mode="waves",
                            amplitude=w.amplitude,
                            wavelength_x=w.wavelength_x,
                            wavelength_y=w.wavelength_y,
                            size=(8.0, 8.0),
                            center=(2.0, 0.0),
                            friction=ground.friction,
                        ).build(),
                    )
                )
            self._worlds[ground] = build_world(robot, terrain, physics_dt=self.episode.physics_dt)
        return self._worlds[ground]

    def run(self, genes: np.ndarray, ground: Ground) -> EpisodeResult:
        e = self.episode
        world = self.world(ground)
        data = world.make_data()
        if ground.waves is not None:  # start standing on the surface under the base
            adr = world.indices.base_qpos
            data.qpos[adr + 2] += world.ground_height(float(data.qpos[adr]), float(data.qpos[adr + 1]))
        mujoco.mj_forward(world.model, data)
        controller = CTRNNGait(self.controller.model_copy(update={"genotype": list(map(float, genes))}))
        result = rollout(world, controller, control_dt=e.control_dt, duration=e.duration, data=data)
        rec, fell = result.recording, result.fell or result.diverged  # a blown-up simulation counts as a fall
        pos, vel, rpy = rec.base_pos, rec.base_lin_vel, rec.rpy
        d = pos[-1] - pos[0]
        path = float(np.linalg.norm(np.diff(pos[:, :2], axis=0), axis=1).sum())
        if e.fitness == "distance-minus-deviation":
            fit = distance_minus_deviation(pos, e.w_y, e.w_z, fell, e.fall_penalty)
        elif e.fitness == "distance-over-time":
            fit = distance_over_time(pos, vel, e.control_dt, e.w_y, e.w_z, e.w_velocity_change, fell, e.fall_penalty)
        else:
            fit = orientation_penalized(pos, rpy, e.w_orientation, fell, e.fall_penalty)
        straight = float(d[0] / path) if path > 1e-6 else 0.0
        return EpisodeResult(float(fit), float(d[0]), float(abs(d[1])), straight, fell, (rec.n - 1) * e.control_dt)


def friction_sweep() -> list[float]:
    """The issue's lateral frictions 0.05, 0.10, ..., 0.95."""
    return [round(0.05 * i, 2) for i in range(1, 20)]
