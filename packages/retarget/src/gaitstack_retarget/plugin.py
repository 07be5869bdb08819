"""Registers the retargeters ``joint-map`` and ``ik`` and the ``gaitstack retarget`` command."""

from __future__ import annotations

import gaitstack

from gaitstack_retarget.retargeters import IKParams, JointMapParams, ik_retargeter, joint_map_retargeter


@gaitstack.hookimpl
def gaitstack_retargeters():
    yield gaitstack.RetargeterSpec(
        "joint-map",
        "Per-joint map q = k_s q_s + k_0 through the robot's mapping file, truncated to limits",
        joint_map_retargeter,
        JointMapParams,
    )
    yield gaitstack.RetargeterSpec(
        "ik", "Keypoint IK (Pinocchio, hard joint limits) seeded by the joint map", ik_retargeter, IKParams
    )


@gaitstack.hookimpl
def gaitstack_cli(app):
    from gaitstack_retarget.retarget_cli import add_retarget_command

    add_retarget_command(app)
