"""Gait tables: the open-loop gait generator's parameters, one TOML file per gait.

Convention of the widely used open-loop gait generator (legs in robot.toml foot order, for the
quadrupeds FR, FL, RR, RL):

``stance_duration`` [s] (n_legs,)
    time each leg spends in stance per cycle.
``duty_factor`` [-] (n_legs,)
    stance share of the full cycle; swing lasts ``stance_duration (1 - duty) / duty``.
``init_phase_full_cycle`` [-] (n_legs,)
    where in its full cycle each leg starts, in [0, 1].
``initial_leg_state`` (n_legs,)
    ``"stance"`` or ``"swing"`` (or 1 / 0): the state the leg's cycle begins with.
``contact_detection_phase_threshold`` [-]
    after this fraction of a state's phase, a sensed contact ends a swing early and a missing
    contact during stance marks the leg as having lost contact.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Literal

import numpy as np
from gaitstack import GaitstackError
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

GAIT_DIR = Path(__file__).parent / "gaits"


class GaitTable(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str
    description: str = ""
    stance_duration: tuple[float, ...] = Field(..., description="[s] per leg")
    duty_factor: tuple[float, ...] = Field(..., description="[-] per leg, in (0, 1]")
    init_phase_full_cycle: tuple[float, ...] = Field(..., description="[-] per leg, in [0, 1]")
    initial_leg_state: tuple[Literal["stance", "swing"], ...] = Field(..., description="per leg")
    contact_detection_phase_threshold: float = Field(0.1, ge=0, le=1)
    notes: str = Field("", description="what was tuned and why")

    @field_validator("initial_leg_state", mode="before")
    @classmethod
    def _states(cls, value):
        return tuple({1: "stance", 0: "swing"}.get(v, v) if not isinstance(v, str) else v for v in value)

    @model_validator(mode="after")
    def _consistent(self) -> GaitTable:
        n = len(self.stance_duration)
        for field in ("duty_factor", "init_phase_full_cycle", "initial_leg_state"):
            if len(getattr(self, field)) != n:
                raise ValueError(f"{field} has {len(getattr(self, field))} entries, stance_duration has {n}")
        if any(not 0 < d <= 1 for d in self.duty_factor):
            raise ValueError("duty_factor must lie in (0, 1]")
        if any(s <= 0 for s in self.stance_duration):
            raise ValueError("stance_duration must be positive")
        if any(not 0 <= p <= 1 for p in self.init_phase_full_cycle):
            raise ValueError("init_phase_full_cycle must lie in [0, 1]")
        return self

    @property
    def n_legs(self) -> int:
        return len(self.stance_duration)

    @property
    def swing_duration(self) -> np.ndarray:
        """[s] (n_legs,); 0 for a leg with duty factor 1 (always in stance)."""
        stance = np.asarray(self.stance_duration)
        duty = np.asarray(self.duty_factor)
        return stance * (1 - duty) / duty

    @property
    def cycle_duration(self) -> np.ndarray:
        """[s] (n_legs,)"""
        return np.asarray(self.stance_duration) + self.swing_duration

    @classmethod
    def from_file(cls, path: Path | str) -> GaitTable:
        path = Path(path)
        try:
            return cls.model_validate(tomllib.loads(path.read_text()))
        except FileNotFoundError:
            raise GaitstackError(f"gait file '{path}' does not exist", where="gait") from None
        except (tomllib.TOMLDecodeError, ValueError) as exc:
            raise GaitstackError(f"invalid gait table: {exc}".replace("\n", " "), where=str(path)) from None


def builtin_gait_files() -> dict[str, Path]:
    return {p.stem: p for p in sorted(GAIT_DIR.glob("*.toml"))}
