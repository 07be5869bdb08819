"""A component named inside another's params (``ComponentRef``): resolved and validated in manifest
phase 2 at any depth, a bare name or a table, clear errors with the nearest name, listed in the
JSON Schema, and built without a hand lookup."""

from __future__ import annotations

import gaitstack
import pytest
from gaitstack import ComponentRef, ManifestError, Params, component_ref
from gaitstack.manifest import loads_manifest, manifest_json_schema
from pydantic import Field


class WiggleParams(Params):
    amplitude: float = Field(0.1, gt=0, description="[rad]")


class ChainParams(Params):
    """A controller whose params name another controller, which may name one in turn."""

    inner: component_ref("controllers") | None = None
    extras: list[component_ref("terrains")] = Field(default_factory=list)


class TaskWithRef(Params):
    duration: float = 1.0
    helper: component_ref("controllers") = Field(default_factory=lambda: component_ref("controllers").of("wiggle"))


class NestingPlugin:
    @gaitstack.hookimpl
    def gaitstack_controllers(self):
        yield gaitstack.ControllerSpec("wiggle", "test", factory=lambda p: ("wiggle", p.amplitude), params=WiggleParams)
        yield gaitstack.ControllerSpec("chain", "test", factory=lambda p: ("chain", p), params=ChainParams)

    @gaitstack.hookimpl
    def gaitstack_tasks(self):
        from gaitstack.sim.rollout import ConstantCommand

        yield gaitstack.TaskSpec(
            "stand-with-ref", "test", factory=lambda p: ConstantCommand(p.duration), params=TaskWithRef
        )


@pytest.fixture
def nesting(register_plugin, testbot):
    register_plugin(NestingPlugin(), "nesting-plugin")


def _manifest(controller: str, task_params: str = "duration = 1.0") -> str:
    return f"""
name = "t"
[robot]
name = "testbot"
[controller]
{controller}
[task]
name = "stand-with-ref"
params = {{ {task_params} }}
"""


def test_nested_references_resolve_at_any_depth(nesting):
    m = loads_manifest(
        _manifest(
            'name = "chain"\nparams = { inner = { name = "chain", params = { inner = '
            '{ name = "wiggle", params = { amplitude = 0.3 } } } }, extras = ["flat"] }'
        )
    )
    chain = m.controller.params
    inner = chain.inner
    assert inner.spec.name == "chain" and inner.validated_params.inner.build() == ("wiggle", 0.3)
    assert chain.extras[0].name == "flat" and chain.extras[0].spec.name == "flat"
    # a default reference in a task's params is resolved too
    assert m.task.params.helper.build() == ("wiggle", 0.1)


@pytest.mark.parametrize(
    "controller, where, nearest",
    [
        ('name = "chain"\nparams = { inner = "wigle" }', "controller.params.inner.name", "wiggle"),
        (
            'name = "chain"\nparams = { inner = { name = "chain", params = { inner = "wigle" } } }',
            "controller.params.inner.params.inner.name",
            "wiggle",
        ),
        ('name = "chain"\nparams = { extras = ["flat", "slpoe"] }', "controller.params.extras[1].name", "slope"),
    ],
)
def test_unknown_nested_name_is_a_manifest_error_with_the_nearest(nesting, controller, where, nearest):
    with pytest.raises(ManifestError) as err:
        loads_manifest(_manifest(controller))
    assert where in str(err.value) and f"Did you mean '{nearest}'" in str(err.value)


def test_bad_nested_param_says_where(nesting):
    with pytest.raises(ManifestError, match=r"controller\.params\.inner\.params\.amplitude: .*greater than 0"):
        loads_manifest(
            _manifest('name = "chain"\nparams = { inner = { name = "wiggle", params = { amplitude = -1 } } }')
        )
    with pytest.raises(
        ManifestError, match=r"controller\.params\.inner\.params\.amplitud: unknown key 'amplitud'.*'amplitude'"
    ):
        loads_manifest(_manifest('name = "chain"\nparams = { inner = { name = "wiggle", params = { amplitud = 1 } } }'))


def test_schema_lists_the_registered_names_of_each_reference(nesting):
    schema = manifest_json_schema()
    refs = {k: v for k, v in schema["$defs"].items() if "x-gaitstack-kind" in v}
    assert refs["ControllerRef"]["x-gaitstack-kind"] == "controllers"
    bare, table = refs["ControllerRef"]["anyOf"]
    assert {"chain", "wiggle", "pd-hold"} <= set(bare["enum"]) and table["properties"]["name"]["enum"] == bare["enum"]
    assert "flat" in refs["TerrainRef"]["anyOf"][0]["enum"]


def test_reference_built_in_code_resolves_on_first_use(nesting):
    ref = component_ref("controllers").of("wiggle", amplitude=0.2)
    assert ref.build() == ("wiggle", 0.2)
    with pytest.raises(gaitstack.GaitstackError, match="unknown controller 'nope'"):
        component_ref("controllers").of("nope").build()
    with pytest.raises(TypeError):
        ComponentRef.of("wiggle").build()
