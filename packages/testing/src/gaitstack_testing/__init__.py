"""gaitstack-testing: pytest fixtures and a conformance check for gaitstack plugin authors.

Installing this distribution registers a pytest plugin (entry point ``pytest11``) with fixtures:

``gaitstack_register_plugin``
    ``gaitstack_register_plugin(obj, name)`` registers an object or module of hookimpls for one
    test and always unregisters it afterwards.
``gaitstack_registry``
    The process-wide registry.

and :func:`check_components`, which builds and steps every registered component::

    from gaitstack_testing import check_components

    def test_my_plugin_conforms():
        report = check_components(robot="a1", only_providers={"my-gaitstack-plugin"})
        assert report.ok, report.summary()
"""

from gaitstack_testing.conformance import (
    ConformanceReport,
    ConformanceResult,
    check_component,
    check_components,
)

__all__ = ["ConformanceReport", "ConformanceResult", "check_component", "check_components"]
