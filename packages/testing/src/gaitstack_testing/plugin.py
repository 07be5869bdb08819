"""The pytest plugin: fixtures for testing gaitstack plugins."""

from __future__ import annotations

import pytest

from gaitstack.plugin_manager import get_plugin_manager
from gaitstack.registry import get_registry


@pytest.fixture
def gaitstack_register_plugin():
    """Register plugins for one test: ``gaitstack_register_plugin(obj, name, distribution="test")``."""
    manager = get_plugin_manager()
    names: list[str] = []

    def register(plugin, name: str, distribution: str = "test") -> str:
        names.append(manager.register(plugin, name, distribution))
        return name

    yield register
    for name in reversed(names):
        manager.unregister(name)


@pytest.fixture
def gaitstack_registry():
    """The process-wide component registry."""
    return get_registry()
