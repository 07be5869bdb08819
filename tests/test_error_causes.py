"""Errors that name the cause, through the CLI: a component whose first-party package is absent or
disabled names the package and how to get it; a name that a failed plugin may provide names that
plugin and its error. And the first-party table matches what the packages register."""

from __future__ import annotations

from importlib import metadata

import pytest
from gaitstack import plugin_manager as pm_module
from gaitstack.cli import main
from gaitstack.first_party import FIRST_PARTY
from gaitstack.registry import get_registry, reset_registry

QUICKSTART = "integration/manifests/quickstart.toml"


@pytest.fixture
def fresh_manager(monkeypatch):
    """A process manager rebuilt for the test (and rebuilt again after it)."""
    pm_module.reset_plugin_manager()
    reset_registry()
    yield monkeypatch
    pm_module.reset_plugin_manager()
    reset_registry()


def _cli(args, capsys) -> tuple[int, str]:
    code = main(args)
    return code, " ".join(capsys.readouterr().err.split())


def test_disabled_first_party_package_is_named(fresh_manager, capsys):
    fresh_manager.setenv("GAITSTACK_DISABLE_PLUGINS", "gaitstack-mpc")
    code, err = _cli(["validate", QUICKSTART], capsys)
    assert code == 2 and "unknown controller 'convex-mpc'" in err
    assert "provided by gaitstack-mpc, which is installed but disabled" in err


def test_missing_first_party_package_names_the_install_command(fresh_manager, capsys):
    real = metadata.entry_points

    def without_mpc(group):
        return [ep for ep in real(group=group) if ep.dist is None or ep.dist.name != "gaitstack-mpc"]

    fresh_manager.setattr(pm_module.metadata, "entry_points", without_mpc)
    code, err = _cli(["validate", QUICKSTART], capsys)
    assert code == 2 and "provided by gaitstack-mpc, which is not installed: `uv add gaitstack-mpc`" in err


def test_component_of_a_plugin_that_failed_to_load_names_the_plugin_and_its_error(fresh_manager, capsys, tmp_path):
    real = metadata.entry_points

    class Dist:
        name, version = "gaitstack-boxes", "0.1"

    broken = metadata.EntryPoint(name="boxes", value="gaitstack_boxes_not_installed.plugin", group="gaitstack")
    object.__setattr__(broken, "dist", Dist())
    fresh_manager.setattr(pm_module.metadata, "entry_points", lambda group: [*real(group=group), broken])
    manifest = tmp_path / "m.toml"
    manifest.write_text(
        open(QUICKSTART).read().replace('{ name = "flat", params = { friction = 0.8 } }', '{ name = "box-field" }')
    )
    code, err = _cli(["validate", str(manifest)], capsys)
    assert code == 2 and "unknown terrain 'box-field'" in err
    assert "gaitstack-boxes:boxes: ModuleNotFoundError" in err and "failed to load" in err


def test_first_party_table_matches_the_registered_components():
    registry = get_registry()
    for kind, table in FIRST_PARTY.items():
        specs = registry.specs(kind)
        for name, dist in table.items():
            assert name in specs and specs[name].provider == dist, (kind, name, dist)
        unlisted = {n: s.provider for n, s in specs.items() if s.provider.startswith("gaitstack-") and n not in table}
        assert unlisted == {}, f"add to FIRST_PARTY['{kind}']: {unlisted}"
