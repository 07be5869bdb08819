"""Registers controller ``convex-mpc`` and the built-in gaits."""

from __future__ import annotations

import gaitstack
from gaitstack import NoParams

from gaitstack_mpc.convex_mpc_controller import ConvexMPC, ConvexMPCParams
from gaitstack_mpc.gait_table import GaitTable, builtin_gait_files


@gaitstack.hookimpl
def gaitstack_controllers():
    yield gaitstack.ControllerSpec(
        "convex-mpc",
        "Convex MPC (single rigid body, OSQP) with an open-loop gait generator, 12-DoF quadrupeds",
        ConvexMPC,
        ConvexMPCParams,
    )


@gaitstack.hookimpl
def gaitstack_gaits():
    for name, path in builtin_gait_files().items():
        table = GaitTable.from_file(path)
        yield gaitstack.GaitSpec(name, table.description, factory=lambda p, _t=table: _t, params=NoParams)
