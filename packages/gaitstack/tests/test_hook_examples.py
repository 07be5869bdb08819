"""Every registration hook's docstring example runs as written: executed as a module, registered
as a plugin, its component found in the registry and built from default params."""

from __future__ import annotations

import importlib.util
import re
import sys
import textwrap
import types

import gaitstack
import pytest
from gaitstack import hookspecs
from gaitstack.registry import KINDS, get_registry

NEEDS = {
    "gaitstack_gaits": "gaitstack_mpc",
    "gaitstack_planners": "gaitstack_planner_rrt",
    "gaitstack_followers": "gaitstack_planner_rrt",
    "gaitstack_retargeters": "gaitstack_retarget",
    "gaitstack_reward_machines": "gaitstack_reward_machines",
    "gaitstack_optimizers": "gaitstack_evo",
    "gaitstack_reward_terms": "gaitstack_rewards",
}


def example_of(hook: str) -> str:
    doc = getattr(hookspecs, hook).__doc__
    match = re.search(r"Example plugin::\n\n(.*)", doc, re.S)
    assert match, f"{hook} has no example plugin"
    return textwrap.dedent(match.group(1)).strip() + "\n"


@pytest.mark.parametrize("kind", KINDS)
def test_hook_docstring_example_runs_as_written(kind, register_plugin, tmp_path):
    hook = f"gaitstack_{kind}"
    needed = NEEDS.get(hook)
    if needed and importlib.util.find_spec(needed) is None:
        pytest.skip(f"the example imports {needed}, not installed here")
    module = types.ModuleType(f"example_{kind}")
    module.__file__ = str(tmp_path / "plugin.py")
    sys.modules[module.__name__] = module
    try:
        exec(compile(example_of(hook), f"<{hook} example>", "exec"), module.__dict__)
        register_plugin(module, f"example-{kind}", "example-dist")
        mine = {name: spec for name, spec in get_registry().specs(kind).items() if spec.provider == "example-dist"}
        assert len(mine) == 1, mine
        ((name, spec),) = mine.items()
        if kind == "robots":
            assert spec.folder == tmp_path / "my-dog"
            return
        params = spec.params()
        if kind == "optimizers":
            import numpy as np
            from gaitstack_evo.bounds import Bounds

            opt = spec.factory(params, Bounds.of([0.0, 0.0], [1.0, 1.0]), np.random.default_rng(0))
            for _ in range(20):
                xs = opt.ask()
                opt.tell(xs, np.sum((xs - 0.3) ** 2, axis=1))
            assert opt.best_cost < 0.5 * 0.18  # better than the start at the centre (0.08)
            return
        component = spec.factory(params)
        expected = {
            "controllers": gaitstack.Controller,
            "tasks": gaitstack.Task,
            "terrains": gaitstack.Terrain,
            "sensors": gaitstack.Sensor,
        }
        if kind == "schedulers":
            assert component.update(gaitstack.TerrainEstimate(label="stairs", confidence=0.9), 0.0) == "stairs"
            assert component.update(gaitstack.TerrainEstimate(label="slope", confidence=0.9), 0.1) == "walk"
        if kind == "perceptors":
            import numpy as np

            estimate = component.perceive({"depth": np.full((30, 40), 0.3, dtype=np.float32)})
            assert isinstance(estimate, gaitstack.TerrainEstimate) and estimate.label == "wall"
        if kind == "localizers":
            import numpy as np

            state = types.SimpleNamespace(
                t=0.0, base_pos=np.zeros(3), base_lin_vel=np.array([0.5, 0.0, 0.0]), rpy=np.zeros(3)
            )
            grid = gaitstack.GridMap(np.zeros((4, 4), bool), np.ones((4, 4), bool), 0.5, (0.0, 0.0))
            component.reset(None, state, grid)
            state.t = 2.0
            component.update(state, {})
            assert np.allclose(component.estimate(), [1.0, 0.0, 0.0])
        if kind in expected:
            assert isinstance(component, expected[kind])
        if kind == "reward_terms":
            import numpy as np
            from gaitstack_rewards.reward_batch import RewardBatch

            assert component(RewardBatch(q=np.zeros((3, 2)))).tolist() == [1.0, 1.0, 1.0]
    finally:
        sys.modules.pop(module.__name__, None)


def test_terrain_and_controller_examples_run_in_a_manifest(register_plugin, testbot, tmp_path, manifest_text):
    for kind in ("terrains", "controllers"):
        module = types.ModuleType(f"example_{kind}_run")
        exec(compile(example_of(f"gaitstack_{kind}"), kind, "exec"), module.__dict__)
        register_plugin(module, f"example-{kind}-run")
    text = manifest_text(controller="limp", terrain='[{ name = "flat" }, { name = "pillar", params = { x = 3.0 } }]')
    result = gaitstack.build(gaitstack.loads_manifest(text)).run(tmp_path / "run", write=False)
    assert result.metrics["fell"]  # the limp controller lets the robot collapse
