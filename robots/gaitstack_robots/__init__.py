"""gaitstack-robots: the robot folders (MJCF + robot.toml + README) shipped with gaitstack."""

from gaitstack_robots.plugin import ROBOT_NAMES, robot_folder

__all__ = ["ROBOT_NAMES", "robot_folder"]
