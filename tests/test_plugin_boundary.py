"""The plugin boundary: plugin packages import only the author API (what ``gaitstack`` exports);
the lint rule (ruff TID251, configured in the workspace pyproject) fails on an internal import."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import gaitstack
import pytest

ROOT = Path(__file__).resolve().parents[1]
PLUGIN_SOURCES = [p for p in (ROOT / "packages").glob("*/src") if p.parent.name != "gaitstack"] + [
    ROOT / "robots" / "gaitstack_robots",
    ROOT / "tests" / "fixtures",
]


def test_plugin_sources_import_only_from_gaitstack_itself():
    internal = re.compile(r"^\s*(from gaitstack\.[a-z_.]+ import|import gaitstack\.)", re.M)
    offenders = [
        f"{f.relative_to(ROOT)}: {m.group(0).strip()}"
        for root in PLUGIN_SOURCES
        for f in root.rglob("*.py")
        for m in internal.finditer(f.read_text())
    ]
    assert offenders == []


def test_every_name_of_the_author_api_resolves():
    for name in gaitstack.__all__:
        assert getattr(gaitstack, name) is not None, name


@pytest.mark.parametrize(
    "line, banned",
    [
        ("from gaitstack.sim.recorder import Recording", True),
        ("from gaitstack.world.builder import build_world", True),
        ("import gaitstack.cli", True),
        ("from gaitstack import Recording, build_world", False),
    ],
)
def test_lint_rule_rejects_an_internal_import_in_a_plugin(line, banned):
    ruff = shutil.which("ruff") or (str(Path(__import__("sys").executable).with_name("ruff")))
    if not Path(ruff).exists():
        pytest.skip("ruff is not installed (the workspace's dev group has it)")
    out = subprocess.run(
        [ruff, "check", "--select", "TID251", "--stdin-filename", "packages/evo/src/gaitstack_evo/new_module.py", "-"],
        input=line + "\n",
        text=True,
        capture_output=True,
        cwd=ROOT,
    )
    assert (out.returncode != 0) == banned, out.stdout
    if banned:
        assert "TID251" in out.stdout and "import the name from `gaitstack`" in out.stdout


def test_loading_every_plugin_leaves_the_heavy_libraries_unimported():
    """`gaitstack run` loads every plugin to add their commands; a module-level import of torch,
    scipy.stats, matplotlib or Pinocchio in a plugin costs every command seconds of start-up
    (scipy.stats in the AMCL module alone was 3 s). They belong inside the functions that use them."""
    import subprocess
    import sys

    heavy = ["torch", "scipy.stats", "scipy.optimize", "matplotlib", "pinocchio", "stable_baselines3", "ray"]
    code = (
        "import sys; from gaitstack.plugin_manager import get_plugin_manager; "
        "m = get_plugin_manager(); m.hook.gaitstack_cli.get_hookimpls(); "
        "from gaitstack import get_registry; get_registry(); "
        f"print(' '.join(h for h in {heavy!r} if h in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == [], f"imported while loading the plugins: {out}"
