"""Judging a run's gait switches against the course it crossed.

The course's features come from the world's terrain (``perceive_course.course_truth``: (start, end,
class) along x [m]). At base position x, the gaits a switch may choose are the gaits of the features
that lie ahead within ``look_ahead`` m or still under the robot (until its base is ``rear`` m past the
feature's end); where there are none, the flat gaits (the flat terrain's gait, and run). A switch into any other gait is
false. A feature is met in the right gait when the gait running as the base reaches its start is the
feature's; ``before_m`` = feature start - base x at the switch into that gait is how early it came
(positive: before the robot reached the terrain; a gait kept from the feature before counts with
that feature's switch). A feature reached in another gait is missed; one never reached is not judged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from gaitstack_scheduler.switching_rule import TERRAIN_GAITS


@dataclass(frozen=True)
class JudgedSwitch:
    t: float
    x: float  # base x at the switch [m]
    to_gait: str
    allowed: tuple[str, ...]
    correct: bool


def allowed_gaits(
    x: float,
    features: list[tuple[float, float, str]],
    terrain_gaits: dict[str, str] | None = None,
    look_ahead: float = 1.0,
    rear: float = 0.3,
) -> tuple[str, ...]:
    """The gaits a scheduler may choose with its base at x [m] (see the module)."""
    gaits = terrain_gaits or TERRAIN_GAITS
    near = [gaits[cls] for start, end, cls in features if start - look_ahead <= x <= end + rear]
    return tuple(dict.fromkeys(near)) if near else (gaits.get("flat", "walk"), "run")


def judge_switches(
    switches: list[tuple[float, float, str]],
    features: list[tuple[float, float, str]],
    *,
    start_gait: str = "walk",
    final_x: float = float("inf"),
    terrain_gaits: dict[str, str] | None = None,
    look_ahead: float = 1.0,
    rear: float = 0.3,
) -> dict[str, Any]:
    """Verdicts on the (t [s], base x [m], gait switched to) of a run, in time order, against the
    course's features; ``final_x`` is as far as the base got.

    Returns ``{"switches": [JudgedSwitch...], "false_switches": n, "features": [{"class", "start",
    "reached", "gait", "before_m"}...], "missed": n}``.
    """
    gaits = terrain_gaits or TERRAIN_GAITS
    judged = []
    for t, x, gait in switches:
        allowed = allowed_gaits(x, features, gaits, look_ahead, rear)
        judged.append(JudgedSwitch(t, x, gait, allowed, gait in allowed))
    per_feature = []
    for start, _end, cls in features:
        running, since = start_gait, None
        for s in judged:  # the gait in force when the base reached the start
            if s.x > start:
                break
            running, since = s.to_gait, s.x
        reached = final_x >= start
        per_feature.append(
            {
                "class": cls,
                "start": start,
                "reached": reached,
                "gait": running if reached else None,
                "before_m": None if since is None or not reached else start - since,
            }
        )
    return {
        "switches": judged,
        "false_switches": sum(not s.correct for s in judged),
        "features": per_feature,
        "missed": sum(f["reached"] and f["gait"] != gaits[f["class"]] for f in per_feature),
    }
