"""``scheduled``: run the gait a scheduler picks from what a perceptor sees.

Each control tick: when the camera sensor (``sensor``, an ``rgbd-camera`` in the manifest's
``[[sensors]]``) has a new reading, the perceptor turns it into a :class:`gaitstack.TerrainEstimate`
(told the camera's nominal mount, which the reading carries), the scheduler into a gait name, and
on a change the new gait's controller takes over: ``takeover(previous, context, state)`` when it
has one (convex-mpc carries its gait generator, references and ground estimate across), else a
fresh ``reset``. Every estimate, switch and the running gait are recorded (``signals``: drawn on the
timeline plot ``schedule.png`` in the run folder; the switch list is in metrics.json). Where the
world has terrain features (slope, stairs, overhead bar), every switch is judged against them
(``course_judge``): metrics.json gains ``false_switches``, ``missed_terrains`` and, per feature, the
gait it was met in and how far before it the switch came (``before_m``).

The gait set names a registered controller per gait; it must hold every gait the scheduler's
``terrain_gaits`` can ask for, checked when the manifest is validated.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from gaitstack import ControlContext, Controller, JointCommand, Params, RobotState, VelocityCommand, component_ref
from gaitstack_perception.camera_model import CameraModel
from pydantic import Field, model_validator

from gaitstack_scheduler.course_judge import judge_switches
from gaitstack_scheduler.heading import ground_heading

ControllerRef = component_ref("controllers")
PerceptorRef = component_ref("perceptors")
SchedulerRef = component_ref("schedulers")

TERRAIN_CODES = {"flat": 0, "slope": 1, "stairs": 2, "passage": 3}


class ScheduledParams(Params):
    gaits: dict[str, ControllerRef] = Field(..., description="controller of each gait, by gait name")
    perceptor: PerceptorRef = Field(default_factory=lambda: PerceptorRef.of("depth-geometry"), description="perceptor")
    scheduler: SchedulerRef = Field(default_factory=lambda: SchedulerRef.of("gait-scheduler"), description="scheduler")
    sensor: str = Field("head", description="id of the rgbd-camera sensor in the manifest's [[sensors]]")
    start_gait: str = Field("walk", description="gait at the start")
    steer: bool = Field(False, description="add a yaw rate towards the passable ground's centre line")
    steer_gain: float = Field(1.0, ge=0, description="yaw rate per rad of heading error [1/s]")
    steer_band: tuple[float, float] = Field(
        (2.0, 4.5), description="ahead distances whose passable ground sets the heading [m] (heading.ground_heading)"
    )

    @model_validator(mode="after")
    def _gait_set_covers_the_scheduler(self) -> ScheduledParams:
        wanted = getattr(self.scheduler.validated_params, "terrain_gaits", None)
        needed = set(wanted.values()) if wanted else set()
        needed.add(self.start_gait)
        if getattr(self.scheduler.validated_params, "explore", False):
            needed.add("run")
        missing = sorted(needed - set(self.gaits))
        if missing:
            raise ValueError(
                f"the gait set lacks {missing}, which the scheduler can ask for; it has {sorted(self.gaits)}"
            )
        return self


class Scheduled(Controller):
    def __init__(self, params: ScheduledParams) -> None:
        self.p = params

    def reset(self, context: ControlContext, state: RobotState) -> None:
        self.context = context
        self.controllers = {name: ref.build() for name, ref in self.p.gaits.items()}
        for controller in self.controllers.values():
            controller.reset(context, state)
        self.perceptor = self.p.perceptor.build()
        self.scheduler = self.p.scheduler.build()
        self.gait = self.p.start_gait
        if hasattr(self.scheduler, "gait"):
            self.scheduler.gait = self.gait
        self.estimate = None
        self._last_frame_t = -math.inf
        self.log: list[dict[str, Any]] = []
        self._final_x = -math.inf

    def compute(self, state: RobotState, command: VelocityCommand) -> JointCommand:
        reading = self.context.sensors.get(self.p.sensor)
        if reading is None:
            from gaitstack import GaitstackError

            raise GaitstackError(
                f"no reading from sensor '{self.p.sensor}'",
                where="controller.params.sensor",
                choices=list(self.context.sensors),
                fix="Add an rgbd-camera under [[sensors]] with that id",
            )
        if float(reading["t"]) > self._last_frame_t:
            self._last_frame_t = float(reading["t"])
            self.estimate = self.perceptor.perceive(reading, CameraModel.from_reading(reading))
            gait = self.scheduler.update(self.estimate, state.t)
            self.log.append(
                {
                    "t": state.t,
                    "x": float(state.base_pos[0]),
                    "terrain": self.estimate.label,
                    "confidence": self.estimate.confidence,
                    "boundary": self.estimate.boundary_distance,
                    "gait": gait,
                }
            )
            if gait != self.gait:
                previous, nxt = self.controllers[self.gait], self.controllers[gait]
                if hasattr(nxt, "takeover"):
                    nxt.takeover(previous, self.context, state)
                else:
                    nxt.reset(self.context, state)
                self.gait = gait
        self._final_x = max(self._final_x, float(state.base_pos[0]))
        if self.p.steer and self.estimate is not None and self.estimate.passable_points is not None:
            yaw = ground_heading(self.estimate.passable_points, *self.p.steer_band)
            command = VelocityCommand(command.vx, command.vy, command.yaw_rate + self.p.steer_gain * yaw)
        return self.controllers[self.gait].compute(state, command)

    def signals(self) -> dict[str, Any]:
        e = self.estimate
        gaits = list(self.p.gaits)
        out = {
            "gait_index": np.array(gaits.index(self.gait)),
            "terrain_seen": np.array(TERRAIN_CODES.get(e.label, -1) if e else -1),
            "terrain_confidence": np.array(e.confidence if e else 0.0),
            "terrain_boundary": np.array(min(e.boundary_distance, 10.0) if e else 10.0),
        }
        out.update(self.controllers[self.gait].signals())
        return out

    def metrics(self) -> dict[str, Any]:
        x_at = {r["t"]: r["x"] for r in self.log}
        switches = [
            {
                "t": s.t,
                "x": x_at.get(s.t),
                "from": s.from_gait,
                "to": s.to_gait,
                "terrain": s.terrain,
                "boundary_m": s.boundary_distance,
            }
            for s in getattr(self.scheduler, "switches", [])
        ]
        out: dict[str, Any] = {
            "gaits": list(self.p.gaits),
            "switches": switches,
            "frames": len(self.log),
            "final_gait": self.gait,
        }
        from gaitstack_perception.perceive_course import course_truth

        features = course_truth([(name, terrain.params) for name, terrain in self.context.world.terrains])
        if features and all(s["x"] is not None for s in switches):
            gaits = getattr(getattr(self.scheduler, "params", None), "terrain_gaits", None)
            verdict = judge_switches(
                [(s["t"], s["x"], s["to"]) for s in switches],
                features,
                start_gait=self.p.start_gait,
                final_x=self._final_x,
                terrain_gaits=gaits,
            )
            for record, judged in zip(switches, verdict["switches"], strict=True):
                record["correct"] = judged.correct
            out.update(
                false_switches=verdict["false_switches"],
                missed_terrains=verdict["missed"],
                terrains=verdict["features"],
            )
        return out

    def write_plots(self, recording, run_dir: Path) -> dict[str, Path]:
        if not self.log:
            return {}
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        t = np.array([r["t"] for r in self.log])
        gaits = list(self.p.gaits)
        fig, axes = plt.subplots(3, 1, figsize=(9, 6), sharex=True)
        axes[0].step(t, [TERRAIN_CODES.get(r["terrain"], -1) for r in self.log], where="post", color="tab:orange")
        axes[0].set_yticks(list(TERRAIN_CODES.values()), list(TERRAIN_CODES))
        axes[0].set_ylabel("terrain seen")
        axes[1].plot(t, [r["confidence"] for r in self.log], color="tab:green", label="confidence")
        axes[1].plot(t, [min(r["boundary"], 5.0) for r in self.log], color="tab:blue", label="boundary [m]")
        axes[1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
        axes[2].step(t, [gaits.index(r["gait"]) for r in self.log], where="post", color="black")
        axes[2].set_yticks(range(len(gaits)), gaits)
        axes[2].set_ylabel("gait")
        axes[2].set_xlabel("time [s]")
        for s in getattr(self.scheduler, "switches", []):
            for ax in axes:
                ax.axvline(s.t, color="0.6", ls="--", lw=0.8)
        fig.tight_layout()
        path = run_dir / "schedule.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return {"schedule": path}
