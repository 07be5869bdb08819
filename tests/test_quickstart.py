"""The README's main command, as a user runs it."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_quickstart_writes_a_run_folder(tmp_path):
    out = subprocess.run(
        [
            sys.executable,
            "-c",
            "import sys; from gaitstack.cli import main; sys.exit(main(sys.argv[1:]))",
            "run",
            str(ROOT / "integration/manifests/quickstart.toml"),
            "--out",
            str(tmp_path / "run"),
        ],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert out.returncode == 0, out.stderr
    assert (
        f"run folder: {tmp_path / 'run'}" in " ".join(out.stdout.split()).replace(" /", "/")
        or "run folder:" in out.stdout
    )
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert not metrics["fell"] and metrics["success"]
    assert metrics["duration_s"] > 5.9
    assert metrics["mean_abs_error"]["vx"] < 0.05  # convex MPC trots at the commanded 0.3 m/s
    assert metrics["distance_m"] > 1.0
    for name in (
        "velocity.png",
        "base.png",
        "footfalls.png",
        "torques.png",
        "mpc.png",
        "timeseries.npz",
        "manifest.toml",
    ):
        assert (tmp_path / "run" / name).is_file()


def test_every_manifest_in_integration_validates():
    import os

    from gaitstack.manifest import load_manifest

    manifests = sorted((ROOT / "integration/manifests").glob("*.toml"))
    assert manifests
    import gaitstack

    shared = gaitstack.data_dir() is not None and gaitstack.data_dir().is_dir()
    cwd = os.getcwd()
    os.chdir(ROOT)  # manifests name files relative to the repository root
    try:
        for path in manifests:
            if "${GAITSTACK_DATA}" in path.read_text() and not shared:
                continue  # needs the real data (GAITSTACK_DATA unset)
            load_manifest(path)
    finally:
        os.chdir(cwd)
