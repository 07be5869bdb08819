"""The orchestrator's built-in components, registered like any other plugin."""

from __future__ import annotations

import gaitstack
from gaitstack.builtins.joint_replay import JointReplay, JointReplayParams
from gaitstack.builtins.pd_hold import PDHold, PDHoldParams
from gaitstack.builtins.stand_task import Stand, StandParams
from gaitstack.builtins.track_velocity_task import TrackVelocity, TrackVelocityParams
from gaitstack.sensors.rgbd_camera import RGBDCamera, RGBDCameraParams
from gaitstack.specs import ControllerSpec, SensorSpec, TaskSpec, TerrainSpec
from gaitstack.world.box_obstacle import BoxObstacle, BoxParams
from gaitstack.world.flat import FlatGround, FlatParams
from gaitstack.world.heightfield import Heightfield, HeightfieldParams
from gaitstack.world.overhead_bar import OverheadBar, OverheadBarParams
from gaitstack.world.slope import Slope, SlopeParams
from gaitstack.world.stairs import Stairs, StairsParams


@gaitstack.hookimpl
def gaitstack_terrains():
    yield TerrainSpec("flat", "Flat ground plane at z = 0 with a chosen friction", FlatGround, FlatParams)
    yield TerrainSpec("slope", "A ramp of a given angle with a plateau, up or down", Slope, SlopeParams)
    yield TerrainSpec("stairs", "A staircase: step height, depth, count, up or down", Stairs, StairsParams)
    yield TerrainSpec("box", "A box obstacle or platform", BoxObstacle, BoxParams)
    yield TerrainSpec("overhead-bar", "A bar overhead that leaves a narrow passage", OverheadBar, OverheadBarParams)
    yield TerrainSpec(
        "heightfield", "Rough ground or x/y waves as a MuJoCo heightfield", Heightfield, HeightfieldParams
    )


@gaitstack.hookimpl
def gaitstack_controllers():
    yield ControllerSpec("pd-hold", "Hold a named robot.toml pose under joint PD", PDHold, PDHoldParams)
    yield ControllerSpec(
        "joint-replay", "Play a joint trajectory file (.npz/.csv) under joint PD", JointReplay, JointReplayParams
    )


@gaitstack.hookimpl
def gaitstack_tasks():
    yield TaskSpec("stand", "Zero command; success if the robot stays up, in place, at height", Stand, StandParams)
    yield TaskSpec(
        "track-velocity",
        "Stand, then follow velocity commands; scores tracking error",
        TrackVelocity,
        TrackVelocityParams,
    )


@gaitstack.hookimpl
def gaitstack_sensors():
    yield SensorSpec(
        "rgbd-camera",
        "Body-mounted RGB-D camera: RGB, metric depth and geom labels, with noise profiles",
        RGBDCamera,
        RGBDCameraParams,
    )
