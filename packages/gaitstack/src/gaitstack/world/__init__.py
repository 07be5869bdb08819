"""World building: a robot MJCF plus terrain features, composed with ``mujoco.MjSpec``."""

from gaitstack.world.builder import World, build_world
from gaitstack.world.terrain import Terrain

__all__ = ["Terrain", "World", "build_world"]
