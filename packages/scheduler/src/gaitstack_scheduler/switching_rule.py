"""``gait-scheduler``: which gait to run, from a stream of terrain estimates.

The method's rule: for a non-flat terrain, switch to its gait when the estimate's confidence
``p > min_confidence`` (0.9), the terrain was seen in more than ``min_frames`` (5) consecutive
frames, and the distance to its boundary ``x < switch_distance`` (1 m); otherwise keep the current
gait. On flat ground with nothing else seen, walk (or run when ``explore``).

Seven options beyond it, all off by default (the method's rule): ``window_frames`` — a terrain
counts as seen when more than ``min_frames`` of the last ``window_frames`` frames read it
confidently, not necessarily in a row (one misread frame on an approach does not restart the count;
the boundary is the terrain's latest read); ``leave_frames`` — a terrain gait is
left for the flat gait only after flat ground was seen that many consecutive frames (hysteresis:
one stray flat frame on a staircase does not end the stair gait); ``leave_when_clear`` — for that
count, a frame whose terrain lies farther ahead than ``switch_distance`` is flat ground too (the
ground up to its boundary is flat: off a ramp with stairs in view, the ramp's gait is left before
the stairs); ``min_dwell`` [s] — no switch within that time of the last one; ``ahead_only`` —
terrain classes switched to from another terrain gait only when their boundary lies ahead (a
"slope" that starts behind a robot on a staircase is the staircase it stands on, misread);
``enter_ahead`` — from the flat gait, a terrain gait only for a terrain whose boundary lies ahead
(on flat ground, a terrain that began behind the robot is the floor misread: it was never seen
approaching); ``via_flat`` — terrain classes switched to only from the flat gait (never straight
from another terrain gait, whatever the boundary says).
"""

from __future__ import annotations

from collections import Counter, deque
from dataclasses import dataclass, field

from gaitstack import GaitstackError, Params, TerrainEstimate
from pydantic import Field, model_validator

TERRAIN_GAITS = {"flat": "walk", "slope": "slope", "stairs": "stairs", "passage": "crouch"}
"""The gait each terrain class needs (names in the gait set)."""


class GaitSchedulerParams(Params):
    min_confidence: float = Field(0.9, ge=0, le=1, description="confidence a detection must exceed [-]")
    min_frames: int = Field(5, ge=0, description="consecutive frames a terrain must be seen more than")
    switch_distance: float = Field(1.0, gt=0, description="switch when the boundary is closer than this [m]")
    window_frames: int = Field(
        0,
        ge=0,
        description="seen = more than min_frames confident reads among the last window_frames frames, "
        "not necessarily consecutive (0: the method's consecutive frames)",
    )
    explore: bool = Field(False, description="run instead of walk on open flat ground")
    leave_frames: int = Field(
        0, ge=0, description="hysteresis: flat frames in a row before leaving a terrain gait (0: off)"
    )
    leave_when_clear: bool = Field(
        False,
        description="for leave_frames, a frame whose terrain lies beyond switch_distance counts as flat ground "
        "(the ground up to its boundary is flat)",
    )
    min_dwell: float = Field(0.0, ge=0, description="no switch within this long of the last one [s] (0: off)")
    enter_ahead: bool = Field(
        False,
        description="from the flat gait, switch only to a terrain whose boundary lies ahead (> 0): on flat "
        "ground, a terrain that began behind the robot is the floor misread",
    )
    ahead_only: tuple[str, ...] = Field(
        (),
        description="terrain classes switched to from another terrain gait only when they start ahead "
        "(boundary > 0): on a terrain, such a detection that starts behind the robot is the terrain it "
        "stands on, misread (e.g. 'slope' for a camera that reads descending steps as a ramp)",
    )
    via_flat: tuple[str, ...] = Field(
        (),
        description="terrain classes switched to only from the flat gait, never straight from another "
        "terrain gait (the terrain gait is held until flat ground ends it): for a camera that misreads the "
        "terrain it stands on as this class, boundary ahead or not",
    )
    terrain_gaits: dict[str, str] = Field(
        default_factory=lambda: dict(TERRAIN_GAITS), description="gait name for each terrain class"
    )

    @model_validator(mode="after")
    def _window_holds_the_frames(self) -> GaitSchedulerParams:
        if self.window_frames and self.window_frames <= self.min_frames:
            raise ValueError(
                f"window_frames {self.window_frames} cannot hold more than min_frames {self.min_frames} reads: "
                f"set it above {self.min_frames}, or 0 for consecutive frames"
            )
        return self


@dataclass
class Switch:
    """One decision to change gait."""

    t: float
    from_gait: str
    to_gait: str
    terrain: str
    boundary_distance: float
    confidence: float


@dataclass
class GaitScheduler:
    params: GaitSchedulerParams = field(default_factory=GaitSchedulerParams)
    gait: str = ""
    switches: list[Switch] = field(default_factory=list)
    _streak_label: str = ""
    _streak: int = 0
    _flat_streak: int = 0
    _last_switch_t: float = -1e9

    def __post_init__(self) -> None:
        self._window: deque[TerrainEstimate | None] = deque(maxlen=max(self.params.window_frames, 1))
        missing = sorted({"flat", "slope", "stairs", "passage"} - set(self.params.terrain_gaits))
        if missing:
            raise GaitstackError(f"terrain_gaits names no gait for {missing}", where="scheduler.params.terrain_gaits")
        self.gait = self.gait or self._flat_gait

    @property
    def _flat_gait(self) -> str:
        return "run" if self.params.explore else self.params.terrain_gaits["flat"]

    def update(self, estimate: TerrainEstimate, t: float) -> str:
        """The gait to run after seeing ``estimate`` at time ``t`` [s]."""
        p = self.params
        confident = estimate.confidence > p.min_confidence
        if estimate.label == self._streak_label and confident:
            self._streak += 1
        else:
            self._streak_label, self._streak = (estimate.label, 1) if confident else ("", 0)
        clear = p.leave_when_clear and estimate.boundary_distance >= p.switch_distance
        self._flat_streak = self._flat_streak + 1 if estimate.label == "flat" or clear else 0
        seen = self._terrain_seen(estimate, confident)
        target = self.gait
        if seen is not None and seen.boundary_distance < p.switch_distance:
            on_terrain = self.gait not in (self._flat_gait, p.terrain_gaits["flat"])
            behind_checked = seen.label in p.ahead_only if on_terrain else p.enter_ahead
            ahead = seen.boundary_distance > 0 or not behind_checked
            allowed = not (on_terrain and seen.label in p.via_flat)
            if ahead and allowed:
                target = p.terrain_gaits[seen.label]
        elif (estimate.label == "flat" or clear) and self.gait in (
            p.terrain_gaits[c] for c in ("slope", "stairs", "passage")
        ):
            if p.leave_frames == 0 or self._flat_streak >= p.leave_frames:
                target = self._flat_gait
        if target != self.gait and t - self._last_switch_t >= p.min_dwell:
            cause = seen or estimate  # the read the switch acts on
            self.switches.append(Switch(t, self.gait, target, cause.label, cause.boundary_distance, cause.confidence))
            self.gait, self._last_switch_t = target, t
        return self.gait

    def _terrain_seen(self, estimate: TerrainEstimate, confident: bool) -> TerrainEstimate | None:
        """The non-flat terrain seen enough to switch on (its latest read), or None."""
        p = self.params
        if not p.window_frames:
            seen = estimate.label != "flat" and confident and self._streak > p.min_frames
            return estimate if seen else None
        self._window.append(estimate if confident and estimate.label != "flat" else None)
        reads = Counter(e.label for e in self._window if e is not None)
        if not reads:
            return None
        label, count = reads.most_common(1)[0]
        if count <= p.min_frames:
            return None
        return next(e for e in reversed(self._window) if e is not None and e.label == label)
