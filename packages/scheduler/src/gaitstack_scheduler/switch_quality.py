"""Switching quality on recorded perception sequences: correct and false switches over approaches.

An approach: the robot walks at ``speed`` towards a terrain whose boundary starts ``start`` m ahead,
reaches it and walks on it for ``on_terrain`` s; perception reports at ``rate`` Hz. A recorded
sequence is the list of (t, TerrainEstimate, true boundary distance) of one approach. Synthetic
sequences (``synthetic_approach``) draw the estimates the way the depth-geometry perceptor errs:
detection from ``detect_range`` m, confidence 0.92-1.0 when right, boundary noise, and with ``noise``
a share of frames with a wrong class at confidence 0.6-1.0 (stray flat frames on the terrain among them).

Scoring (``score``): a switch to the terrain's gait while the true boundary is within ``window`` m (1 m plus three sigma of the boundary noise)
(or the robot is on it) is correct; any other switch is false (a terrain gait with no such terrain
near, leaving the terrain's gait before the end of the approach); an approach with no correct switch
is a miss.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from gaitstack import TerrainEstimate

from gaitstack_scheduler.switching_rule import TERRAIN_GAITS


@dataclass(frozen=True)
class Approach:
    terrain: str
    frames: list[tuple[float, TerrainEstimate, float]]  # (t [s], estimate, true boundary distance [m])


def synthetic_approach(
    terrain: str,
    rng: np.random.Generator,
    *,
    noise: float = 0.0,
    speed: float = 0.5,
    start: float = 4.0,
    on_terrain: float = 4.0,
    rate: float = 5.0,
    detect_range: float = 3.5,
    boundary_sigma: float = 0.08,
) -> Approach:
    frames = []
    labels = ("flat", "slope", "stairs", "passage")
    duration = start / speed + on_terrain
    for k in range(int(duration * rate) + 1):
        t = k / rate
        distance = max(start - speed * t, 0.0)
        seen = distance < detect_range
        label = terrain if seen else "flat"
        confidence = float(rng.uniform(0.92, 1.0))  # what depth-geometry reports when right
        if rng.random() < noise:
            label = str(rng.choice([c for c in labels if c != label]))
            confidence = float(rng.uniform(0.6, 1.0))  # its mistakes are often confident too
        boundary = distance + rng.normal(0, boundary_sigma) if label != "flat" else float("inf")
        estimate = TerrainEstimate(label=label, confidence=confidence, boundary_distance=float(boundary))
        frames.append((t, estimate, distance))
    return Approach(terrain, frames)


@dataclass
class SwitchScore:
    correct: int = 0
    false: int = 0
    missed: int = 0
    distances: list[float] | None = None  # true boundary distance at each correct switch [m]

    def as_dict(self) -> dict:
        d = self.distances or []
        return {
            "correct": self.correct,
            "false": self.false,
            "missed": self.missed,
            "switch_distance_m_median": float(np.median(d)) if d else None,
        }


def score(make_scheduler, approaches: list[Approach], window: float = 1.3) -> SwitchScore:
    out = SwitchScore(distances=[])
    for approach in approaches:
        scheduler = make_scheduler()
        wanted = TERRAIN_GAITS[approach.terrain]
        hit = False
        for t, estimate, distance in approach.frames:
            before = len(scheduler.switches)
            scheduler.update(estimate, t)
            for switch in scheduler.switches[before:]:
                if switch.to_gait == wanted and distance <= window and not hit:
                    hit = True
                    out.correct += 1
                    out.distances.append(distance)
                else:
                    out.false += 1
        out.missed += 0 if hit else 1
    return out
