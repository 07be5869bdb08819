"""The fire-scene course: its surface heights, walls, passage and labels, as the method sizes them."""

from __future__ import annotations

import gaitstack
import mujoco
import numpy as np
import pytest

pytest.importorskip("gaitstack_robots")

MANIFEST = """name = "fire-scene-check"
[robot]
name = "humanoid22"
[world]
terrain = [{ name = "flat" }, { name = "fire-scene", params = { start_x = 3.0, gap = 3.0 } }]
[controller]
name = "pd-hold"
[task]
name = "stand"
params = { duration = 0.2 }
"""


@pytest.fixture(scope="module")
def course():
    stack = gaitstack.build(gaitstack.loads_manifest(MANIFEST))
    scene = next(t for name, t in stack.world.terrains if name == "fire-scene")
    return stack.world, scene.params


def test_the_features_have_the_methods_sizes(course):
    world, p = course
    (r0, r1, rc), (s0, s1, sc), (q0, q1, qc) = p.course_features()
    assert (rc, sc, qc) == ("slope", "stairs", "passage")
    assert r1 - r0 == pytest.approx(4.4) and s1 - s0 == pytest.approx(14.0) and q1 - q0 == pytest.approx(3.0)
    h = lambda x, y=0.0: world.ground_height(x, y)  # noqa: E731
    assert h(r0 - 0.5) == pytest.approx(0.0)
    assert h(r0 + 2.2) == pytest.approx(0.4)  # the ramp's top
    run = 0.4 / np.tan(np.radians(15.0))
    assert h(r0 + run / 2) == pytest.approx(0.2, abs=1e-6)  # 15 deg
    profile = np.array([h(x) for x in np.linspace(s0, s1, 2000)])  # along the staircase
    assert profile.max() == pytest.approx(1.35)  # 9 steps of 0.15 m
    steps = np.diff(profile)
    assert set(np.round(steps[np.abs(steps) > 1e-6], 3)) == {0.15, -0.15}  # every riser 15 cm, up then down
    assert h(s1 + 0.5) == pytest.approx(0.0) and h(q0 + 1.5) == pytest.approx(0.0)
    assert h(r0 + 2.2, 0.75) == 0.0  # 1.4 m wide: the floor beside its top, then the rack
    assert h(r0 + 2.2, 1.0) > 1.7


def test_the_passage_is_narrow_and_low_and_the_racks_close_the_way_round(course):
    world, p = course
    model, data = world.model, world.make_data()
    mujoco.mj_forward(model, data)
    q0 = p.course_features()[2][0]

    def hit(origin, direction) -> tuple[float, str]:
        geom = np.array([-1], dtype=np.int32)
        dist = mujoco.mj_ray(model, data, np.array(origin, float), np.array(direction, float), None, 1, -1, geom)
        return dist, mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, int(geom[0])) or ""

    up, name = hit([q0 + 1.5, 0.0, 0.5], [0, 0, 1])
    assert 0.5 + up == pytest.approx(1.6, abs=1e-6) and name.startswith("debris__")
    left, name = hit([q0 + 1.5, 0.0, 0.5], [0, 1, 0])
    assert left == pytest.approx(0.4, abs=1e-6) and name.startswith("wall__")
    beside_ramp, name = hit([p.start_x + 2.2, 0.0, 0.8], [0, 1, 0])
    assert beside_ramp == pytest.approx(0.8, abs=1e-6) and name.startswith("shelf__")  # no way round the ramp
    names = {mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in range(model.ngeom)}
    for cls in ("slope", "steps", "shelf", "hydrant", "exit", "wall", "debris"):
        assert any(n.startswith(f"{cls}__") for n in names), cls
