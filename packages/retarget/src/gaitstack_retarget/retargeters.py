"""The two registered retargeting methods."""

from __future__ import annotations

from pathlib import Path

from gaitstack.robot import RobotDescription
from gaitstack.specs import Params
from pydantic import Field

from gaitstack_retarget.motion_clip import MotionClip
from gaitstack_retarget.retarget_pipeline import RetargetResult, retarget


class JointMapParams(Params):
    mapping: str | None = Field(None, description="mapping file; default <robot folder>/retarget/deepmimic.toml")


class IKParams(JointMapParams):
    foot_lock: bool = Field(False, description="pin stance feet (and hold them flat) to cut sliding")


class JointMapRetargeter:
    name = "joint-map"

    def __init__(self, params: JointMapParams | None = None) -> None:
        self.params = params or JointMapParams()

    def retarget(self, clip: MotionClip, robot: RobotDescription) -> RetargetResult:
        mapping = Path(self.params.mapping) if self.params.mapping else None
        return retarget(clip, robot, "joint-map", mapping_path=mapping)


class IKRetargeter:
    name = "ik"

    def __init__(self, params: IKParams | None = None) -> None:
        self.params = params or IKParams()

    def retarget(self, clip: MotionClip, robot: RobotDescription) -> RetargetResult:
        mapping = Path(self.params.mapping) if self.params.mapping else None
        return retarget(clip, robot, "ik", mapping_path=mapping, foot_lock=self.params.foot_lock)
