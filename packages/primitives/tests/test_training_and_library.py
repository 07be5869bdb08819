"""Training at a tiny budget learns (the mean episode return rises), checkpoints resume, the ONNX
export matches the torch policy, and the primitive runs from a manifest in a fresh simulation."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import numpy as np
import pytest
from gaitstack import api
from gaitstack.errors import GaitstackError

pytest.importorskip("stable_baselines3")

TRAIN = textwrap.dedent("""\
    name = "train-tiny"
    seed = 1
    [robot]
    name = "aliengo"
    [controller]
    name = "primitive"
    params = {{ name = "aliengo-tiny" }}
    [task]
    name = "train-primitive"
    [task.params]
    total_timesteps = {total}
    checkpoint_every = 4096
    library = "{library}"
    [task.params.env]
    reward_machine = "trot"
    episode_s = 4.0
    kp = 40.0
    kd = 1.0
    action_scale = 0.25
    heading_gain = 1.0
    [task.params.ppo]
    n_envs = 16
    n_steps = 64
    batch_size = 256
    n_epochs = 4
    net_arch = [64, 32]
    max_action_std = 0.3
    """)


def eval_manifest(
    folder: Path | str,
    robot: str = "aliengo",
    *,
    terrain: str = '[{ name = "flat" }]',
    duration: float = 2.0,
    stand_time: float = 0.5,
    vx: float = 0.5,
    detect_falls: bool = False,
) -> str:
    return textwrap.dedent(f"""\
        name = "eval-tiny"
        [robot]
        name = "{robot}"
        [world]
        terrain = {terrain}
        [controller]
        name = "primitive"
        params = {{ name = "{folder}" }}
        [task]
        name = "track-velocity"
        params = {{ duration = {duration}, stand_time = {stand_time}, command = [{vx}, 0.0, 0.0] }}
        [run]
        physics_dt = 0.005
        control_dt = 0.02
        detect_falls = {str(detect_falls).lower()}
        """)


def export_of_state(out: Path) -> tuple[Path, Path]:
    """(state folder, the primitive exported from it): tests that extend the run export elsewhere."""
    state = out / "run" / "checkpoint"
    samples = json.loads((state / "state.json").read_text())["num_timesteps"]
    for prim in sorted(out.glob("library*/aliengo-tiny")):
        if json.loads((prim / "primitive.json").read_text())["training"]["timesteps"] == samples:
            return state, prim
    raise AssertionError("no export of the current state")


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("train")
    library = out / "library"
    metrics = api.run_job(api.loads_manifest(TRAIN.format(total=24576, library=library)), out=out / "run")
    return out, library / "aliengo-tiny", metrics


@pytest.mark.slow
def test_tiny_training_raises_the_mean_episode_return(trained):
    _, folder, metrics = trained
    rows = [line.split(",") for line in (folder / "learning_curve.csv").read_text().splitlines()]
    header, rows = rows[0], rows[1:]
    ret = [float(r[header.index("ep_return")]) for r in rows]
    ret = [r for r in ret if np.isfinite(r)]
    assert len(ret) >= 20
    first, last = np.mean(ret[:5]), np.mean(ret[-5:])
    assert last > first + 100, (first, last)
    for name in ("policy.onnx", "primitive.json", "train.toml", "learning_curve.png"):
        assert (folder / name).is_file()
    assert not list(folder.glob("*.zip")) and not list(folder.glob("*.pkl"))  # no pickles in a primitive
    state = trained[0] / "run" / "checkpoint"
    assert sorted(p.name for p in state.iterdir()) == [
        "environments.npz",
        "learning_curve.csv.gz",
        "normalizer.npz",
        "state.json",
        "tensors.safetensors",
    ]
    assert (trained[0] / "run" / "tb").is_dir()
    std = [float(r[header.index("action_std")]) for r in rows]
    assert max(std) <= 0.3 + 1e-6 < np.exp(-1.0)  # capped below log_std_init's 0.37 at every rollout
    outside = [float(r[header.index("action_mean_outside")]) for r in rows]
    assert all(0.0 <= v <= 1.0 for v in outside) and outside[0] < 0.05  # a fresh policy's means start near 0


@pytest.mark.slow
def test_resume_continues_from_the_checkpoint(trained):
    out, _, first = trained
    more = api.run_job(api.loads_manifest(TRAIN.format(total=28672, library=out / "library2")), out=out / "run")
    assert more["resumed_from"] == first["timesteps"]
    assert more["timesteps"] >= 28672


@pytest.mark.slow
def test_fine_tune_starts_from_a_training_state(trained, tmp_path):
    out, folder, _ = trained
    run = out / "run"
    start = json.loads((run / "checkpoint" / "state.json").read_text())["num_timesteps"]  # (another test may extend it)
    text = TRAIN.format(total=start + 4096, library=tmp_path / "library").replace(
        "checkpoint_every = 4096", f'checkpoint_every = 4096\ninit_from = "{run}"'
    )
    more = api.run_job(api.loads_manifest(text), out=tmp_path / "run")
    assert more["resumed_from"] == start and more["timesteps"] >= start + 4096
    curve = (tmp_path / "library" / "aliengo-tiny" / "learning_curve.csv").read_text().splitlines()
    assert len(curve) - 1 > len((folder / "learning_curve.csv").read_text().splitlines()) - 1  # lineage kept
    with pytest.raises(GaitstackError, match="no training state in 'nope'"):
        api.run_job(
            api.loads_manifest(text.replace(f'init_from = "{run}"', 'init_from = "nope"')), out=tmp_path / "run2"
        )
    with pytest.raises(GaitstackError, match="no training state"):  # a library primitive is ONNX only
        api.run_job(
            api.loads_manifest(text.replace(f'init_from = "{run}"', f'init_from = "{folder}"')), out=tmp_path / "run3"
        )


@pytest.mark.slow
def test_onnx_export_matches_the_torch_policy(trained):
    from gaitstack_primitives.policy_export import OnnxPolicy
    from gaitstack_primitives.train_job import model_from_state

    state, folder = export_of_state(trained[0])
    meta = json.loads((folder / "primitive.json").read_text())
    model = model_from_state(state, n_envs=1)[0]
    norm = meta["normalizer"]
    rng = np.random.default_rng(0)
    raw = rng.normal(0, 1, (256, meta["observation"]["size"])).astype(np.float32) * 2
    normed = np.clip(
        (raw - np.array(norm["mean"])) / np.sqrt(np.array(norm["var"]) + norm["epsilon"]), -norm["clip"], norm["clip"]
    ).astype(np.float32)
    torch_actions, _ = model.predict(normed, deterministic=True)
    onnx_actions = OnnxPolicy(folder / "policy.onnx")(raw)
    assert np.max(np.abs(onnx_actions - np.clip(torch_actions, -1, 1))) <= 1e-5


@pytest.mark.slow
def test_primitive_controller_runs_and_refuses_another_robot(trained):
    _, folder, _ = trained
    result = api.run(api.loads_manifest(eval_manifest(folder)), write=False)
    assert result.metrics["duration_s"] == pytest.approx(2.0, abs=0.03)
    assert "machine_state" in result.recording.extra
    with pytest.raises(GaitstackError, match="trained for robot 'aliengo'"):
        api.run(api.loads_manifest(eval_manifest(folder, robot="a1")), write=False)
    with pytest.raises(GaitstackError, match="no trained primitive 'nope'"):
        api.run(api.loads_manifest(eval_manifest(Path("nope"))), write=False)


@pytest.mark.slow
def test_eval_scores_episodes_and_every_matching_automaton(trained, tmp_path):
    from gaitstack_primitives.primitive_eval import evaluate_manifest

    _, folder, _ = trained
    manifest = tmp_path / "eval.toml"
    manifest.write_text(eval_manifest(folder))
    summary = evaluate_manifest(manifest, episodes=2, out=tmp_path / "eval")
    assert summary["episodes"] == 2 and summary["automaton"] == "trot"
    assert {"follow_share/trot", "follow_share/bound", "follow_share/pace", "mean_abs_heading_change_rad"} <= set(
        summary
    )
    assert (tmp_path / "eval" / "episode-0" / "metrics.json").is_file()
    data = json.loads((tmp_path / "eval" / "eval.json").read_text())
    assert len(data["episodes"]) == 2 and data["episodes"][0]["base_yaw"] != data["episodes"][1]["base_yaw"]
    for axis in ("vx", "vy"):  # the summary's tracking errors are the episodes' means
        assert summary[f"mean_{axis}_error"] == pytest.approx(np.mean([e[f"{axis}_error"] for e in data["episodes"]]))


@pytest.mark.slow
def test_onnx_primitive_in_a_fresh_run_walks_like_the_torch_policy_in_training(trained):
    """The torch policy in the training environment and the ONNX primitive in the gaitstack run loop,
    from the same start and under the same command, trace the same base path."""
    from gaitstack_primitives.env_params import CommandParams
    from gaitstack_primitives.gait_library import find_primitive
    from gaitstack_primitives.locomotion_env import LocomotionEnv
    from gaitstack_primitives.train_job import model_from_state

    state, folder = export_of_state(trained[0])
    prim = find_primitive(str(folder))
    model = model_from_state(state, n_envs=1)[0]
    # the training env as the primitive records it (robot, machine, PD, action range, heading hold)
    env = LocomotionEnv(prim.env_params(init_noise=0.0, commands=CommandParams(mode="fixed", fixed=(0.5, 0.0, 0.0))))
    assert (env.batch.p.action_scale, env.batch.p.heading_gain) == (0.25, 1.0) and np.allclose(env.batch.kp, 40.0)
    obs, _ = env.reset(seed=0)
    xs = []
    for _ in range(50):
        action, _ = model.predict(prim.normalize(obs), deterministic=True)
        obs, _, term, _, _ = env.step(action)
        xs.append(env.batch.qpos[0, :3].copy())
        if term:
            break
    text = (
        eval_manifest(folder)
        .replace("stand_time = 0.5", "stand_time = 0.0")
        .replace("duration = 2.0", "duration = 1.0")
    )
    run = api.run(api.loads_manifest(text), write=False)
    walked = run.recording.base_pos[1 : len(xs) + 1]
    assert np.max(np.abs(walked - np.array(xs)[: len(walked)])) < 0.01


@pytest.mark.slow
def test_primitives_add_promotes_only_onnx_and_json(trained, tmp_path):
    from gaitstack_primitives.library_cli import add_primitive

    out, folder, _ = trained
    dest = add_primitive(out / "run" if (out / "run" / "library").is_dir() else folder, tmp_path / "lib")
    assert sorted(p.name for p in dest.iterdir()) == ["policy.onnx", "primitive.json"]
    with pytest.raises(GaitstackError, match="already holds 'aliengo-tiny'"):
        add_primitive(folder, tmp_path / "lib")
    assert add_primitive(folder, tmp_path / "lib", force=True) == dest
    with pytest.raises(GaitstackError, match="no trained primitives"):
        add_primitive(tmp_path, tmp_path / "lib")


def test_init_from_refuses_pickle_files_without_loading_them(tmp_path):
    """A folder of SB3 files whose pickle would write a marker file when loaded: the job refuses it
    by name and the payload never runs."""
    import pickle

    marker = tmp_path / "payload-ran"

    class Payload:
        def __reduce__(self):
            return (Path.write_text, (marker, "pwned"))

    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "vecnormalize.pkl").write_bytes(pickle.dumps(Payload()))
    (bad / "policy.zip").write_bytes(pickle.dumps(Payload()))
    text = TRAIN.format(total=4096, library=tmp_path / "library").replace(
        "checkpoint_every = 4096", f'checkpoint_every = 4096\ninit_from = "{bad}"'
    )
    with pytest.raises(GaitstackError, match="pickle-based files, which gaitstack never loads"):
        api.run_job(api.loads_manifest(text), out=tmp_path / "run")
    assert not marker.exists()


def _run_train_process(manifest: Path, out: Path):
    import subprocess
    import sys

    return subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys; from gaitstack.cli import main; sys.exit(main(sys.argv[1:]))",
            "train",
            str(manifest),
            "--out",
            str(out),
            "-q",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )


def _checkpointed_samples(folder) -> int:
    """The sample count of the checkpoint in ``folder`` (0 while none is complete on disk)."""
    import json

    try:
        return int(json.loads((folder / "state.json").read_text())["num_timesteps"])
    except (OSError, ValueError, KeyError):  # none yet, or between the atomic renames
        return 0


@pytest.mark.slow
def test_train_killed_at_random_moments_and_resumed_ends_equal_to_the_uninterrupted_run(tmp_path):
    """SIGKILL at 5 random moments, resumed each time from what is on disk: the same learning curve
    and bit-identical weights, optimiser and normaliser as a run that was never stopped.

    The moments are drawn in training progress, not in seconds (a fast machine once finished the
    whole run inside a drawn sleep): each kill comes once the checkpoint on disk has passed a drawn
    sample count, after a drawn number of further polls, so it may land mid-rollout, mid-update or
    mid-checkpoint."""
    import signal
    import time

    from gaitstack_primitives.learning_curve_csv import read_learning_curve
    from safetensors.numpy import load_file

    text = TRAIN.format(total=10240, library=tmp_path / "library").replace(
        "checkpoint_every = 4096", "checkpoint_every = 1024"
    )
    manifest = tmp_path / "train.toml"
    manifest.write_text(text)
    whole = _run_train_process(manifest, tmp_path / "whole")
    assert whole.wait(timeout=600) == 0, whole.stderr.read()
    rng = np.random.default_rng(7)
    kill_after = np.sort(rng.choice(np.arange(1, 8) * 1024, size=5, replace=False))
    checkpoint = tmp_path / "killed" / "checkpoint"
    kills = 0
    while True:
        proc = _run_train_process(manifest, tmp_path / "killed")
        if kills < 5:
            while proc.poll() is None and _checkpointed_samples(checkpoint) < kill_after[kills]:
                time.sleep(0.02)  # polling only: no assertion depends on how long this takes
            for _ in range(int(rng.integers(0, 20))):
                if proc.poll() is not None:
                    break
                time.sleep(0.01)
            assert proc.poll() is None, f"the run ended before kill {kills + 1}: {proc.stderr.read()}"
            proc.send_signal(signal.SIGKILL)
            proc.wait()
            kills += 1
            continue
        assert proc.wait(timeout=600) == 0, proc.stderr.read()
        break
    assert kills == 5
    a, b = tmp_path / "whole" / "checkpoint", tmp_path / "killed" / "checkpoint"
    assert read_learning_curve(a / "learning_curve.csv.gz") == read_learning_curve(b / "learning_curve.csv.gz")
    ta, tb = load_file(str(a / "tensors.safetensors")), load_file(str(b / "tensors.safetensors"))
    assert ta.keys() == tb.keys() and all(np.array_equal(ta[k], tb[k]) for k in ta)
    with np.load(a / "normalizer.npz") as na, np.load(b / "normalizer.npz") as nb:
        assert all(np.array_equal(na[k], nb[k]) for k in na.files)


@pytest.mark.parametrize(
    "breakage",
    [
        "missing onnx",
        "empty onnx",
        "garbage onnx",
        "bad json",
        "latin-1 json",
        "json list",
        "json without action",
        "json wrong type",
    ],
)
def test_broken_primitive_folder_is_one_paragraph_exit_2(tmp_path, capsys, breakage):
    """The packaged trot, copied and broken one way: `gaitstack run` and `gaitstack eval` exit 2 with
    one paragraph naming the file, never a traceback."""
    import shutil

    from gaitstack.cli import main
    from gaitstack_primitives.gait_library import find_primitive

    folder = tmp_path / "broken"
    shutil.copytree(find_primitive("aliengo-trot-gated").folder, folder)
    meta = json.loads((folder / "primitive.json").read_text())
    if breakage == "missing onnx":
        (folder / "policy.onnx").unlink()
    elif breakage == "empty onnx":
        (folder / "policy.onnx").write_bytes(b"")
    elif breakage == "garbage onnx":
        (folder / "policy.onnx").write_bytes(b"\x00\xff" * 100)
    elif breakage == "bad json":
        (folder / "primitive.json").write_text('{"name": "x",')
    elif breakage == "latin-1 json":
        (folder / "primitive.json").write_bytes('{"name": "Sch\xfctt"}'.encode("latin-1"))
    elif breakage == "json list":
        (folder / "primitive.json").write_text("[1, 2]")
    elif breakage == "json without action":
        meta.pop("action")
        (folder / "primitive.json").write_text(json.dumps(meta))
    else:
        meta["control_dt"] = "fast"
        (folder / "primitive.json").write_text(json.dumps(meta))
    manifest = tmp_path / "eval.toml"
    manifest.write_text(eval_manifest(folder))
    for args in (
        ["run", str(manifest), "--out", str(tmp_path / "run")],
        ["eval", str(manifest), "--episodes", "1", "--out", str(tmp_path / "eval")],
    ):
        code = main(args)
        err = capsys.readouterr().err
        assert code == 2, (args, err)
        assert "Traceback" not in err and "error:" in err and str(folder) in " ".join(err.split()).replace(" /", "/")


@pytest.mark.slow
def test_evaluations_keep_the_best_policy_and_the_library_gets_it(tmp_path):
    """Evaluations every 2048 samples on 4 held-out episodes: their figures are in the learning curve,
    primitive.json names the one that chose the exported weights (the best return, not necessarily
    the last), the exported normaliser is the best's, the state carries the best weights, and a
    resumed run keeps the best."""
    import onnxruntime as ort
    from gaitstack_primitives.learning_curve_csv import read_learning_curve
    from safetensors.numpy import load_file

    text = TRAIN.format(total=8192, library=tmp_path / "library").replace(
        "checkpoint_every = 4096", "checkpoint_every = 4096\nevaluation = { every = 2048, episodes = 4, seed = 7 }"
    )
    metrics = api.run_job(api.loads_manifest(text), out=tmp_path / "run")
    rows = [
        r for r in read_learning_curve(tmp_path / "run" / "checkpoint" / "learning_curve.csv.gz") if "eval/return" in r
    ]
    assert len(rows) == 3  # at 2048, 4096, 6144 (the 8192 mark is the end of the run: no update after it)
    best = max(rows, key=lambda r: r["eval/return"])
    selected = metrics["selected"]
    assert selected["timesteps"] == best["timesteps"]  # evaluated after that rollout's update
    assert selected["score"] == pytest.approx(best["eval/return"], rel=1e-5)
    meta = json.loads((tmp_path / "library" / "aliengo-tiny" / "primitive.json").read_text())
    assert meta["training"]["selected"]["timesteps"] == selected["timesteps"]
    state = load_file(str(tmp_path / "run" / "checkpoint" / "tensors.safetensors"))
    assert any(k.startswith("best.policy.") for k in state)
    session = ort.InferenceSession(str(tmp_path / "library" / "aliengo-tiny" / "policy.onnx"))
    assert session.get_inputs()[0].shape[-1] == len(meta["normalizer"]["mean"])
    norm = json.loads((tmp_path / "library" / "aliengo-tiny" / "primitive.json").read_text())["normalizer"]
    with np.load(tmp_path / "run" / "checkpoint" / "normalizer.npz") as z:
        assert np.allclose(norm["mean"], z["best_obs_mean"])
    more = api.run_job(
        api.loads_manifest(text.replace("total_timesteps = 8192", "total_timesteps = 10240")), out=tmp_path / "run"
    )
    assert more["selected"]["score"] >= selected["score"]
    # an export-only call (a budget the state already passed) from a named state: the entry records the manifest
    # and the state that made it, and the command that continues it (without the export's budget)
    source = tmp_path / "train.toml"
    source.write_text(
        text.replace(
            "checkpoint_every = 4096", f'checkpoint_every = 4096\nstate_dir = "{tmp_path / "run" / "checkpoint"}"'
        )
    )
    kept = (tmp_path / "run" / "checkpoint" / "state.json").read_bytes()
    api.run_job(source, out=tmp_path / "export", budget=1)
    assert (tmp_path / "run" / "checkpoint" / "state.json").read_bytes() == kept  # exporting leaves the state alone
    record = json.loads((tmp_path / "library" / "aliengo-tiny" / "primitive.json").read_text())["training"]
    assert record["manifest"] == str(source) and record["state"] == str(tmp_path / "run" / "checkpoint")
    assert record["command"] == f"gaitstack train {source}" and record["timesteps"] == 10240


@pytest.mark.slow
def test_fine_tune_from_the_best_evaluated_policy(tmp_path):
    """init_policy = "best": the fine-tune starts from the weights and observation statistics the
    evaluations kept, not the state's last ones; a state without evaluations is refused."""
    from safetensors.numpy import load_file

    text = TRAIN.format(total=8192, library=tmp_path / "library").replace(
        "checkpoint_every = 4096", "checkpoint_every = 4096\nevaluation = { every = 2048, episodes = 4, seed = 7 }"
    )
    api.run_job(api.loads_manifest(text), out=tmp_path / "run")
    init = tmp_path / "run" / "checkpoint"
    saved = load_file(str(init / "tensors.safetensors"))
    best = {k[len("best.policy.") :]: v for k, v in saved.items() if k.startswith("best.policy.")}
    last = {k[len("policy.") :]: v for k, v in saved.items() if k.startswith("policy.")}
    assert any(not np.array_equal(best[k], last[k]) for k in best)  # the best is not the last here
    # a budget the lineage already reached: the fine-tune loads, applies and saves without training
    tune = TRAIN.format(total=8192, library=tmp_path / "library2").replace(
        "checkpoint_every = 4096", f'checkpoint_every = 4096\ninit_from = "{init}"\ninit_policy = "best"'
    )
    api.run_job(api.loads_manifest(tune), out=tmp_path / "tune")
    started = load_file(str(tmp_path / "tune" / "checkpoint" / "tensors.safetensors"))
    for k, v in best.items():
        assert np.array_equal(started[f"policy.{k}"], v), k
    with np.load(init / "normalizer.npz") as a, np.load(tmp_path / "tune" / "checkpoint" / "normalizer.npz") as b:
        assert np.allclose(b["obs_mean"], a["best_obs_mean"])
    plain = TRAIN.format(total=4096, library=tmp_path / "library3")
    api.run_job(api.loads_manifest(plain), out=tmp_path / "plain")
    refused = tune.replace(str(init), str(tmp_path / "plain" / "checkpoint"))
    with pytest.raises(GaitstackError, match="keeps no best evaluated policy"):
        api.run_job(api.loads_manifest(refused), out=tmp_path / "tune2")


@pytest.mark.slow
def test_eval_reports_the_features_touched_and_the_crossings(tmp_path):
    """The library's aliengo trot at 1 m/s for 3 s (2 s after standing: about 2 m): under a bar 0.25 m up
    (below its trunk) every episode touches the bar; under one 1 m up none does, and every episode passes
    x = 1 m (crossed); x = 5 m, which it cannot reach, none."""
    from gaitstack_primitives.primitive_eval import evaluate_manifest

    def summary(clearance: float, cross_x: float, name: str) -> dict:
        manifest = tmp_path / f"{name}.toml"
        bar = f'{{ name = "overhead-bar", params = {{ x = 1.2, clearance = {clearance}, depth = 0.3 }} }}'
        manifest.write_text(
            eval_manifest(
                "aliengo-trot-gated",
                terrain=f'[{{ name = "flat" }}, {bar}]',
                duration=3.0,
                stand_time=1.0,
                vx=1.0,
                detect_falls=True,
            )
        )
        return evaluate_manifest(manifest, episodes=2, out=tmp_path / name, cross_x=cross_x)

    low, high, far = summary(0.25, 1.0, "low"), summary(1.0, 1.0, "high"), summary(1.0, 5.0, "far")
    assert low["touched_episodes"] == {"0:flat": 2, "1:overhead-bar": 2}
    assert high["touched_episodes"] == {"0:flat": 2, "1:overhead-bar": 0}
    assert high["crossed"] == 2 and far["crossed"] == 0 and high["cross_x_m"] == 1.0
    assert "crossed" not in evaluate_manifest(tmp_path / "high.toml", episodes=1, out=tmp_path / "plain")
