"""The pytest plugin: fixtures for testing gaitstack plugins."""

from __future__ import annotations

import contextlib

import pytest
from gaitstack import get_plugin_manager, get_registry


@pytest.fixture
def gaitstack_register_plugin():
    """Register plugins for one test: ``gaitstack_register_plugin(obj, name, distribution="test")``."""
    with contextlib.ExitStack() as stack:
        yield lambda plugin, name, distribution="test": stack.enter_context(
            get_plugin_manager().registered(plugin, name, distribution)
        )


@pytest.fixture
def gaitstack_registry():
    """The process-wide component registry."""
    return get_registry()
