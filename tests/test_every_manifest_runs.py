"""Every scenario in ``integration/manifests`` runs, through the CLI a user types, from this clone alone.

Shortened so that the whole set takes a minute or two: stacks run 1.5 s of simulated time, jobs a few
evaluations or one PPO rollout (into the test's folder, never into the committed training state).
Scenarios that read third-party data (``${GAITSTACK_DATA}``) run only when that variable names it.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MANIFESTS = sorted((ROOT / "integration/manifests").glob("*.toml"))

# the job command for each job task; any other task is a stack for `gaitstack run`
CLI = "import sys; from gaitstack.cli import main; sys.exit(main(sys.argv[1:]))"
JOB_COMMANDS = {
    "evolve-gait": "evolve",
    "tune-gait": "tune",
    "train-primitive": "train",
    "tvae-dataset": "tvae dataset",
    "tvae-train": "tvae train",
    "tvae-latent-ppo": "tvae latent-ppo",
}


def short_duration(manifest: dict) -> float:
    """1.5 s of simulated time, or half a second past the scenario's standing phase."""
    stand_time = manifest["task"].get("params", {}).get("stand_time", 0.0)
    return max(1.5, stand_time + 0.5)


def short_run_arguments(manifest: dict, out: Path) -> list[str]:
    """CLI arguments that run ``manifest`` briefly into ``out``."""
    task = manifest["task"]
    command = JOB_COMMANDS.get(task["name"], "run")
    args = [command, "--out", str(out), "-q"]
    if task["name"] == "perceive-course":  # a job run by `gaitstack run`: a few frames of the course
        return args + ["--set", "task.params.end_x=1.0", "--set", "task.params.video=false"]
    if command == "run":
        duration = short_duration(manifest)
        args += ["--set", f"task.params.duration={duration}", "--set", "run.video=false"]
    elif command in ("train", "tvae latent-ppo"):
        args += [
            "--set",
            f"task.params.state_dir={out / 'state'}",
            "--set",
            "task.params.total_timesteps=1",
            "--set",
            "task.params.ppo.n_envs=2",
            "--set",
            "task.params.ppo.n_steps=64",
            "--set",
            "task.params.ppo.batch_size=64",
            "--set",
            "task.params.ppo.n_epochs=1",
        ]
    elif command == "tvae dataset":  # a few trajectories, one replayed per gait
        args += ["--budget", "4", "--set", "task.params.replay=1"]
    elif command == "tvae train":  # a few hundred samples on a data set of a few trajectories, made first
        args += ["--budget", "512", "--set", f"task.params.dataset={out.parent / 'dataset'}"]
        args += ["--set", "task.params.eval_every=256"]
    else:  # evolve and tune: a handful of evaluations of short episodes
        args += ["--budget", "4", "--set", "task.params.executor.workers=1"]
        params = task.get("params", {})
        if "episode" in params:
            args += ["--set", "task.params.episode.duration=1.0"]
        if "trial" in params:  # corridor trials: 1 m instead of 8, each scored once
            args += ["--set", "task.params.trial.corridor_length=1.0", "--set", "task.params.trial.runup=0.5"]
            args += ["--set", "task.params.repeats=1", "--set", "task.params.final_trials=1"]
    return args


@pytest.mark.slow
@pytest.mark.parametrize("path", MANIFESTS, ids=[p.stem for p in MANIFESTS])
def test_manifest_runs_from_the_cli(path, tmp_path):
    import gaitstack

    text = path.read_text()
    if "${GAITSTACK_DATA}" in text and gaitstack.data_dir() is None:
        pytest.skip("reads third-party data: set GAITSTACK_DATA (see README)")
    manifest = tomllib.loads(text)
    out = tmp_path / "out"
    args = short_run_arguments(manifest, out)
    if manifest["task"]["name"] == "tvae-train":  # its input: a small lifted data set
        made = subprocess.run(
            [sys.executable, "-c", CLI, "tvae", "dataset", str(ROOT / "integration/manifests/tvae-dataset-a1.toml")]
            + ["--budget", "8", "--out", str(tmp_path / "dataset"), "-q", "--set", "task.params.replay=0"],
            capture_output=True,
            text=True,
            timeout=600,
            cwd=ROOT,
        )
        assert made.returncode == 0, made.stderr[-2000:]
    result = subprocess.run(
        [sys.executable, "-c", CLI, *args[0].split(), str(path), *args[1:]],  # "tvae dataset": two words
        capture_output=True,
        text=True,
        timeout=600,
        cwd=ROOT,
    )
    assert result.returncode == 0, f"{' '.join(args)}\n{result.stdout[-2000:]}\n{result.stderr[-2000:]}"
    assert "Traceback" not in result.stderr
    if args[0] == "run" and manifest["task"]["name"] != "perceive-course":
        metrics = json.loads((out / "metrics.json").read_text())
        assert metrics["duration_s"] == pytest.approx(short_duration(manifest), abs=0.05)
        assert not metrics.get("diverged", False)
