"""The evolve-gait and tune-gait jobs: executors agree, evolution improves, a killed run resumes
to the same result, result folders are complete, bad input is refused."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from gaitstack import api
from gaitstack.errors import GaitstackError
from gaitstack_evo.ctrnn_gait import CTRNNGaitParams
from gaitstack_evo.executors import ExecutorParams, make_executor
from gaitstack_evo.gait_episode import EpisodeParams, EpisodeRunner, Ground
from gaitstack_robots import robot_folder


def evolve_manifest(
    budget: int = 40,
    executor: str = "serial",
    sensors: bool = False,
    popsize: int = 10,
    duration: float = 2.0,
    robot: str = "quadruped-ctrnn",
) -> str:
    joints = 'secondary_joint = "ankle", coupled_joint = ""' if robot == "biped" else ""
    return textwrap.dedent(f"""\
        name = "evolve-test"
        seed = 3
        [robot]
        name = "{robot}"
        [controller]
        name = "ctrnn-oscillator"
        params = {{ sensors = {str(sensors).lower()}, offset_scale = 0.3 {", " + joints if joints else ""} }}
        [task]
        name = "evolve-gait"
        [task.params]
        budget = {budget}
        optimizer = {{ name = "ga", params = {{ popsize = {popsize} }} }}
        episode = {{ duration = {duration} }}
        train_frictions = [0.5]
        eval_frictions = [0.1, 0.5, 0.9]
        eval_waves = [{{ amplitude = 0.005 }}]
        executor = {{ kind = "{executor}", workers = 2 }}
        """)


def runner(sensors=False) -> EpisodeRunner:
    return EpisodeRunner(
        str(robot_folder("quadruped-ctrnn")),
        CTRNNGaitParams(sensors=sensors, offset_scale=0.3),
        EpisodeParams(duration=1.0),
    )


def _fitness(item):
    r, genes, ground = item
    return r.run(genes, ground).fitness


class _Eval:
    def __init__(self, r):
        self.r = r

    def __call__(self, genes):
        return self.r.run(genes, Ground(0.5)).fitness


def test_local_processes_give_the_serial_results():
    r = runner()
    genes = list(np.random.default_rng(0).normal(0, 2, (6, 54)).clip(-4, 4))
    with make_executor(ExecutorParams(kind="serial"), _Eval(r)) as serial:
        a = serial.map(genes)
    with make_executor(ExecutorParams(kind="local", workers=2), _Eval(r)) as local:
        b = local.map(genes)
    assert a == b and len(set(a)) > 1


@pytest.mark.slow
def test_ray_executor_with_a_local_instance():
    pytest.importorskip("ray", reason="Ray is not installed (pip install gaitstack-evo[ray])")
    r = runner()
    genes = list(np.random.default_rng(1).normal(0, 2, (4, 54)).clip(-4, 4))
    with make_executor(ExecutorParams(kind="ray", workers=2), _Eval(r)) as ray_exec:
        b = ray_exec.map(genes)
    assert b == [_Eval(r)(g) for g in genes]


def test_episode_reports_a_fall_and_the_penalty():
    r = runner()
    falls = np.zeros(54)
    falls[36:42] = 16.0  # saturated biases: full amplitudes
    falls[48:50] = -1.0  # offsets at their lower bound: crouched hip and knee
    result = r.run(falls, Ground(0.5))
    assert result.fell and result.fitness == -100.0 and result.duration < 1.0
    still = np.zeros(54)
    still[36:42] = -16.0  # silent neurons: zero amplitudes, the robot holds its stand pose
    result = r.run(still, Ground(0.5))
    assert not result.fell and result.duration == pytest.approx(1.0)
    assert abs(result.fitness) < 0.05


def test_wrong_genotype_length_and_unknown_robot_are_clear_errors():
    r = runner()
    with pytest.raises(GaitstackError, match="genotype of length 3, expected 54"):
        r.run(np.zeros(3), Ground(0.5))
    with pytest.raises(GaitstackError, match="unknown robot"):
        api.loads_manifest(evolve_manifest().replace('name = "quadruped-ctrnn"', 'name = "quadruped-ctrn"'))


def test_evolution_improves_and_writes_the_result_folder(tmp_path):
    metrics = api.run_job(api.loads_manifest(evolve_manifest(budget=60)), out=tmp_path)
    history = [line.split(",") for line in (tmp_path / "history.csv").read_text().splitlines()[1:]]
    assert len(history) == 6 and len(history[0]) == 5
    first_best, last_best = float(history[0][1]), float(history[-1][1])
    assert last_best > first_best  # the GA improved on its random N(0, 4) population
    assert metrics["best_fitness"] == pytest.approx(last_best)
    for name in ("best.json", "best.toml", "sweep.json", "sweep.md", "fitness.png", "sweep.png", "checkpoint.json"):
        assert (tmp_path / name).is_file(), name
    sweep = json.loads((tmp_path / "sweep.json").read_text())
    assert [s["friction"] for s in sweep] == [0.1, 0.5, 0.9, 0.5] and sweep[-1]["waves"]
    # the evolved gait on its training friction reproduces in the ordinary run loop (best.toml)
    replay = api.run(
        api.load_manifest(tmp_path / "best.toml", {"task.params.duration": 2.0, "run.physics_dt": 0.002}), write=False
    )
    train = next(s for s in sweep if s["friction"] == 0.5 and not s["waves"])
    assert replay.metrics["forward_m"] == pytest.approx(train["distance"], abs=0.05)


def test_closed_loop_genotype_is_longer_and_runs(tmp_path):
    metrics = api.run_job(api.loads_manifest(evolve_manifest(budget=20, sensors=True)), out=tmp_path)
    assert metrics["genes"] == 54 + 36 and metrics["closed_loop"]


def test_a_killed_run_resumes_to_the_same_result(tmp_path):
    manifest = tmp_path / "m.toml"
    manifest.write_text(evolve_manifest(budget=120, popsize=10, duration=1.5))
    whole = api.run_job(api.load_manifest(manifest), out=tmp_path / "whole")
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    cmd = [sys.executable, "-m", "gaitstack.cli", "evolve", str(manifest), "--out", str(tmp_path / "killed"), "-q"]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    checkpoint = tmp_path / "killed" / "checkpoint.json"
    deadline = time.time() + 60
    while time.time() < deadline:
        if checkpoint.is_file() and len(json.loads(checkpoint.read_text())["entries"]) >= 30:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    logged = len(json.loads(checkpoint.read_text())["entries"])
    assert 30 <= logged < 120, "the run finished before it could be killed; raise the budget"
    resumed = api.run_job(api.load_manifest(manifest), out=tmp_path / "killed")
    assert resumed["replayed"] == logged
    assert resumed["best_fitness"] == whole["best_fitness"]
    best_a = json.loads((tmp_path / "whole" / "best.json").read_text())["controller"]["genotype"]
    best_b = json.loads((tmp_path / "killed" / "best.json").read_text())["controller"]["genotype"]
    assert best_a == best_b
    with pytest.raises(GaitstackError, match="different manifest"):
        api.run_job(api.loads_manifest(evolve_manifest(budget=130)), out=tmp_path / "killed")


def test_cli_evolve_refuses_a_tune_manifest(tmp_path):
    from gaitstack.cli import main

    tune = Path(__file__).parents[3] / "integration" / "manifests" / "tune-rhex-nelder-mead.toml"
    assert main(["evolve", str(tune), "--budget", "2", "--out", str(tmp_path)]) == 2


@pytest.mark.slow
def test_tune_job_runs_trials_and_writes_the_paper_table(tmp_path):
    text = (Path(__file__).parents[3] / "integration" / "manifests" / "tune-rhex-nelder-mead.toml").read_text()
    text = text.replace("corridor_length = 8.0", "corridor_length = 1.0").replace("runup = 1.0", "runup = 0.3")
    text = text.replace("final_trials = 3", "final_trials = 1")
    metrics = api.run_job(api.loads_manifest(text), out=tmp_path, budget=6)
    assert metrics["trials"] == 6 and metrics["pre"]["completed"] == 1
    assert metrics["pre"]["speed"] > 0.2
    summary = (tmp_path / "summary.md").read_text()
    assert "hand-tuned" in summary and "tuned" in summary
    rows = (tmp_path / "history.csv").read_text().splitlines()
    assert len(rows) == 1 + 3
    assert (tmp_path / "tuning.png").is_file()


def _children(pid: int) -> list[int]:
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs Linux /proc to find the workers")
def test_killed_evolve_leaves_no_worker_behind(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    root = Path(__file__).resolve().parents[3]
    proc = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys; from gaitstack.cli import main; sys.exit(main(sys.argv[1:]))",
            "evolve",
            str(root / "integration/manifests/evolve-ctrnn-quadruped.toml"),
            "--budget",
            "400",
            "--out",
            str(tmp_path / "run"),
            "-q",
        ],
        cwd=root,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    workers: list[int] = []
    for _ in range(300):  # wait (up to 60 s) for the pool's two workers
        time.sleep(0.2)
        workers = _children(proc.pid)
        if len(workers) >= 2 or proc.poll() is not None:
            break
    assert len(workers) >= 2, "the evolve job started no worker pool"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    deadline = time.time() + 10
    while time.time() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.2)
    assert not any(_alive(w) for w in workers), f"workers {workers} outlived their parent"
