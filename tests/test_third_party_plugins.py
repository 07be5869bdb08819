"""A third-party plugin package, installed the way a user would, and a plugin broken on import.

Both fixture packages under tests/fixtures are built and installed with ``uv pip install --target``
into a temporary folder put on PYTHONPATH of a ``gaitstack`` subprocess, so the real entry-point
machinery finds them, as it would after ``pip install``.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

FIXTURES = Path(__file__).parent / "fixtures"


@pytest.fixture(scope="module")
def plugin_site(tmp_path_factory) -> Path:
    target = tmp_path_factory.mktemp("site")
    uv = shutil.which("uv")
    packages = [str(FIXTURES / "gaitstack-example-plugin"), str(FIXTURES / "gaitstack-broken-plugin")]
    if uv:
        cmd = [
            uv,
            "pip",
            "install",
            "--quiet",
            "--no-deps",
            "--python",
            sys.executable,
            "--target",
            str(target),
            *packages,
        ]
    else:
        cmd = [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(target), *packages]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return target


def gaitstack_cli(site: Path, *args: str, env_extra: dict | None = None) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(site) + os.pathsep + env.get("PYTHONPATH", "")
    env.update(env_extra or {})
    code = "import sys; from gaitstack.cli import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, env=env, timeout=300)


def test_plugins_lists_example_loaded_and_broken_failed(plugin_site):
    out = gaitstack_cli(plugin_site, "plugins", "--json")
    assert out.returncode == 0, out.stderr
    plugins = {p["name"]: p for p in json.loads(out.stdout)}
    example = plugins["gaitstack-example-plugin:example"]
    assert example["status"] == "loaded" and example["version"] == "0.3.0"
    assert set(example["hooks"]) == {"gaitstack_controllers", "gaitstack_terrains"}
    broken = plugins["gaitstack-broken-plugin:broken"]
    assert broken["status"] == "failed" and "nonexistent_api" in broken["error"]
    assert plugins["builtins"]["status"] == "loaded"
    assert plugins["gaitstack-robots:robots"]["status"] == "loaded"


def test_components_show_the_plugin_provider(plugin_site):
    out = gaitstack_cli(plugin_site, "components", "--json")
    listing = json.loads(out.stdout)
    controllers = {c["name"]: c for c in listing["controllers"]}
    terrains = {t["name"]: t for t in listing["terrains"]}
    assert controllers["example-sway"]["provider"] == "gaitstack-example-plugin"
    assert terrains["example-pillar"]["provider"] == "gaitstack-example-plugin"
    assert controllers["pd-hold"]["provider"] == "gaitstack"


def test_manifest_runs_with_plugin_components(plugin_site, tmp_path):
    manifest = tmp_path / "plugin.toml"
    manifest.write_text(
        textwrap.dedent("""\
        name = "plugin-run"
        [robot]
        name = "a1"
        [world]
        terrain = [{ name = "flat" }, { name = "example-pillar", params = { position = [1.0, 0.5] } }]
        [controller]
        name = "example-sway"
        params = { amplitude = 0.05 }
        [task]
        name = "stand"
        params = { duration = 1.0 }
        """)
    )
    out = gaitstack_cli(plugin_site, "run", str(manifest), "--out", str(tmp_path / "run"), "-q")
    assert out.returncode == 0, out.stderr
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert metrics["controller_name"] == "example-sway" and not metrics["fell"]


def test_disabling_the_plugin_makes_its_names_unknown(plugin_site, tmp_path):
    out = gaitstack_cli(
        plugin_site,
        "components",
        "controllers",
        "--json",
        env_extra={"GAITSTACK_DISABLE_PLUGINS": "gaitstack-example-plugin"},
    )
    assert "example-sway" not in {c["name"] for c in json.loads(out.stdout)["controllers"]}
