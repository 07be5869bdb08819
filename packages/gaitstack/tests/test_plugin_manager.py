"""Entry-point loading, failures and the environment variables, with entry points faked."""

from __future__ import annotations

import sys
import types
from importlib import metadata

import gaitstack
import pytest
from gaitstack import plugin_manager as pm_module
from gaitstack.plugin_manager import PluginManager
from gaitstack.registry import Registry


class FakeDist:
    def __init__(self, name: str) -> None:
        self.name = name
        self.version = "1.2.3"


def fake_entry_point(name: str, module: str, dist: str) -> metadata.EntryPoint:
    ep = metadata.EntryPoint(name=name, value=module, group="gaitstack")
    object.__setattr__(ep, "dist", FakeDist(dist))
    return ep


@pytest.fixture
def fake_plugins(monkeypatch):
    good = types.ModuleType("fake_good_plugin")

    @gaitstack.hookimpl
    def gaitstack_controllers():
        yield gaitstack.ControllerSpec("fake-ctrl", "fake", factory=lambda p: None)

    good.gaitstack_controllers = gaitstack_controllers
    monkeypatch.setitem(sys.modules, "fake_good_plugin", good)
    builtin = fake_entry_point("builtins", "gaitstack.builtins.plugin", "gaitstack")
    eps = [
        builtin,
        fake_entry_point("good", "fake_good_plugin", "gaitstack-good"),
        fake_entry_point("broken", "fake_module_that_does_not_exist", "gaitstack-broken"),
    ]
    monkeypatch.setattr(pm_module.metadata, "entry_points", lambda group: eps if group == "gaitstack" else [])
    return eps


def test_not_loaded_until_first_use(fake_plugins):
    manager = PluginManager()
    assert not manager._loaded
    _ = manager.hook  # first use loads
    assert manager._loaded


def test_broken_plugin_reported_rest_works(fake_plugins):
    manager = PluginManager()
    infos = {i.name: i for i in manager.plugins()}
    assert infos["gaitstack-broken:broken"].status == "failed"
    assert "ModuleNotFoundError" in infos["gaitstack-broken:broken"].error
    assert infos["gaitstack-good:good"].status == "loaded"
    assert infos["gaitstack-good:good"].hooks == ["gaitstack_controllers"]
    controllers = Registry(manager).specs("controllers")
    assert controllers["fake-ctrl"].provider == "gaitstack-good"
    assert "pd-hold" in controllers


def test_disable_plugins(fake_plugins, monkeypatch):
    monkeypatch.setenv("GAITSTACK_DISABLE_PLUGINS", "gaitstack-good, broken")
    manager = PluginManager()
    infos = {i.name: i for i in manager.plugins()}
    assert infos["gaitstack-good:good"].status == "disabled"
    assert infos["gaitstack-broken:broken"].status == "disabled"
    assert "fake-ctrl" not in Registry(manager).specs("controllers")


def test_load_only_selected_plugins_keeps_builtins(fake_plugins, monkeypatch):
    monkeypatch.setenv("GAITSTACK_LOAD_PLUGINS", "gaitstack-good")
    manager = PluginManager()
    infos = {i.name: i for i in manager.plugins()}
    assert infos["builtins"].status == "loaded"
    assert infos["gaitstack-good:good"].status == "loaded"
    assert infos["gaitstack-broken:broken"].status == "disabled"


def test_load_plugins_empty_means_builtins_only(fake_plugins, monkeypatch):
    monkeypatch.setenv("GAITSTACK_LOAD_PLUGINS", "")
    manager = PluginManager()
    statuses = {i.name: i.status for i in manager.plugins()}
    assert statuses == {"builtins": "loaded", "gaitstack-good:good": "disabled", "gaitstack-broken:broken": "disabled"}


def test_import_gaitstack_loads_no_plugin():
    import subprocess

    code = (
        "import gaitstack, sys; from gaitstack.plugin_manager import get_plugin_manager; "
        "m = get_plugin_manager(); print(m._loaded, 'mujoco' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False"]


def test_misspelt_hook_is_a_reported_plugin_failure(fake_plugins, monkeypatch):
    typo = types.ModuleType("fake_typo_plugin")

    @gaitstack.hookimpl
    def gaitstack_controler():
        yield gaitstack.ControllerSpec("never-seen", "typo", factory=lambda p: None)

    typo.gaitstack_controler = gaitstack_controler
    monkeypatch.setitem(sys.modules, "fake_typo_plugin", typo)
    fake_plugins.append(fake_entry_point("typo", "fake_typo_plugin", "gaitstack-typo"))
    manager = PluginManager()
    infos = {i.name: i for i in manager.plugins()}
    info = infos["gaitstack-typo:typo"]
    assert info.status == "failed"
    assert "unknown hook 'gaitstack_controler'" in info.error and "did you mean 'gaitstack_controllers'" in info.error
    assert infos["gaitstack-good:good"].status == "loaded"  # the rest keeps working
    assert manager.pending_hooks() == []
    manager.check_pending()  # nothing pending is left registered
    assert "never-seen" not in Registry(manager).specs("controllers")


def test_registering_a_misspelt_hook_in_process_raises(fake_plugins):
    class Typo:
        @gaitstack.hookimpl
        def gaitstack_terrain(self):
            return []

    manager = PluginManager()
    with pytest.raises(ValueError, match="unknown hook 'gaitstack_terrain'.*did you mean 'gaitstack_terrains'"):
        manager.register(Typo(), "typo")
