from __future__ import annotations

import gaitstack
import pytest
from gaitstack.errors import RegistryError
from gaitstack.registry import get_registry
from gaitstack.specs import ControllerSpec


def test_builtins_registered():
    registry = get_registry()
    assert {"pd-hold", "joint-replay"} <= set(registry.specs("controllers"))
    assert {"flat", "slope", "stairs", "box", "overhead-bar", "heightfield"} <= set(registry.specs("terrains"))
    assert {"stand", "track-velocity"} <= set(registry.specs("tasks"))
    assert registry.get("controllers", "pd-hold").provider == "gaitstack"


def test_unknown_name_suggests_nearest_and_lists_choices():
    with pytest.raises(RegistryError) as info:
        get_registry().get("controllers", "pd-hol", where="controller.name")
    message = info.value.message
    assert "unknown controller 'pd-hol'" in message
    assert "Did you mean 'pd-hold'?" in message
    assert "joint-replay" in message and message.startswith("controller.name:")


def test_kind_accepts_singular_and_rejects_unknown():
    assert get_registry().specs("controller") is get_registry().specs("controllers")
    with pytest.raises(RegistryError, match="Did you mean 'terrains'"):
        get_registry().specs("terain")


def test_duplicate_name_names_both_providers(register_plugin):
    class Dup:
        @gaitstack.hookimpl
        def gaitstack_controllers(self):
            yield ControllerSpec("pd-hold", "a second pd-hold", factory=lambda p: None)

    register_plugin(Dup(), "dup", distribution="gaitstack-dup")
    with pytest.raises(RegistryError) as info:
        get_registry().specs("controllers")
    assert "registered twice" in info.value.message
    assert "gaitstack" in info.value.message and "gaitstack-dup" in info.value.message


@pytest.mark.parametrize("bad", ["PD_Hold", "9lives", "a--b", "", "has space"])
def test_invalid_names_are_rejected(register_plugin, bad):
    class Bad:
        @gaitstack.hookimpl
        def gaitstack_controllers(self):
            yield ControllerSpec(bad, "bad", factory=lambda p: None)

    register_plugin(Bad(), "bad", distribution="gaitstack-bad")
    with pytest.raises(RegistryError, match="invalid controller name"):
        get_registry().specs("controllers")


def test_wrong_record_type_is_an_error(register_plugin):
    class Wrong:
        @gaitstack.hookimpl
        def gaitstack_controllers(self):
            yield gaitstack.TaskSpec("oops", "a task in the controller hook", factory=lambda p: None)

    register_plugin(Wrong(), "wrong", distribution="gaitstack-wrong")
    with pytest.raises(RegistryError, match="yielded TaskSpec"):
        get_registry().specs("controllers")


def test_plugin_whose_hook_raises_is_marked_failed_and_skipped(register_plugin):
    class Raises:
        @gaitstack.hookimpl
        def gaitstack_tasks(self):
            raise RuntimeError("boom")

    register_plugin(Raises(), "raises", distribution="gaitstack-raises")
    assert "stand" in get_registry().specs("tasks")
    info = {i.name: i for i in get_registry().manager.plugins()}["raises"]
    assert info.status == "failed" and "boom" in info.error


def test_unregister_removes_components(register_plugin):
    class Extra:
        @gaitstack.hookimpl
        def gaitstack_controllers(self):
            yield ControllerSpec("extra-ctrl", "extra", factory=lambda p: None)

    register_plugin(Extra(), "extra")
    assert "extra-ctrl" in get_registry().specs("controllers")
    get_registry().manager.unregister("extra")
    assert "extra-ctrl" not in get_registry().specs("controllers")
