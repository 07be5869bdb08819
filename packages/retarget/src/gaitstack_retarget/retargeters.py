"""The two registered retargeting methods: one class, the method fixed at registration."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from gaitstack import Params, RobotDescription
from pydantic import Field

if TYPE_CHECKING:  # the pipeline (scipy, Pinocchio) loads on first use, not with the plugin
    from gaitstack_retarget.motion_clip import MotionClip
    from gaitstack_retarget.retarget_pipeline import Method, RetargetResult


class JointMapParams(Params):
    mapping: str | None = Field(
        None,
        description="mapping file; default: the robot's own for the recognised skeleton (<robot folder>/retarget/*.toml), "
        "else (ik) the keypoint roles of <robot folder>/retarget/roles.toml",
    )


class IKParams(JointMapParams):
    foot_lock: bool = Field(False, description="pin stance feet (and hold them flat) to cut sliding")
    slope_deg: float = Field(
        0.0,
        ge=-30,
        le=30,
        description="derive the motion on a constant incline along the "
        "direction of travel [deg] (up > 0, down < 0); 0: flat ground",
    )
    crouch_depth: float = Field(
        0.0,
        ge=0,
        le=0.4,
        description="derive a crouched version of the motion: pelvis and hands lowered by this much, feet "
        "where the clip put them [m]; 0: as the clip",
    )


class Retargeter:
    def __init__(self, method: Method, params: JointMapParams) -> None:
        self.name, self.params = method, params

    def retarget(self, clip: MotionClip, robot: RobotDescription) -> RetargetResult:
        from gaitstack_retarget.retarget_pipeline import retarget

        mapping = Path(self.params.mapping) if self.params.mapping else None
        return retarget(
            clip,
            robot,
            self.name,
            mapping_path=mapping,
            foot_lock=getattr(self.params, "foot_lock", False),
            slope_deg=getattr(self.params, "slope_deg", 0.0),
            crouch_depth=getattr(self.params, "crouch_depth", 0.0),
        )


def joint_map_retargeter(params: JointMapParams | None = None) -> Retargeter:
    return Retargeter("joint-map", params or JointMapParams())


def ik_retargeter(params: IKParams | None = None) -> Retargeter:
    return Retargeter("ik", params or IKParams())
