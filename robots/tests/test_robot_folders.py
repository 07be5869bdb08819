"""Every robot folder: lint (compiles, limits, poses, Pinocchio parity) and standing under PD."""

from __future__ import annotations

import textwrap

import pytest
from gaitstack import api
from gaitstack.registry import get_registry
from gaitstack.robot_check import check_robot_folder
from gaitstack_robots import ROBOT_NAMES, robot_folder


def test_all_robots_registered_with_provider():
    robots = get_registry().specs("robots")
    for name in ROBOT_NAMES:
        assert robots[name].provider == "gaitstack-robots"
        assert robots[name].folder == robot_folder(name)


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_robot_folder_lint_and_pinocchio_parity(name):
    """MJCF compiles; joint count/order, total mass and foot positions (1e-6 m, 25 random
    configurations) agree between MuJoCo and Pinocchio; limits and poses are consistent."""
    assert check_robot_folder(robot_folder(name), n_configs=25, fk_tolerance=1e-6) == []


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_stands_under_pd_for_5_s(name):
    text = textwrap.dedent(f"""\
        name = "stand-{name}"
        [robot]
        name = "{name}"
        [controller]
        name = "pd-hold"
        [task]
        name = "stand"
        params = {{ duration = 5.0 }}
        """)
    result = api.run(api.loads_manifest(text), write=False)
    m = result.metrics
    assert not m["fell"], m["fall_reason"]
    assert m["duration_s"] == pytest.approx(5.0, abs=0.003)
    assert m["success"], m
    assert result.recording.foot_contact[-1].all()


def test_humanoid_figures():
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(robot_folder("humanoid22") / "humanoid22.xml"))
    assert model.nu == 22 and model.body_mass.sum() == pytest.approx(55.655)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    head = model.geom("head")
    assert data.geom_xpos[head.id][2] + head.size[0] == pytest.approx(1.70, abs=1e-6)


def test_rhex_dimensions():
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(robot_folder("rhex") / "rhex.xml"))
    chassis = model.geom("chassis")
    assert 2 * chassis.size == pytest.approx([0.48, 0.22, 0.125])
    assert model.nu == 6
