"""The CLI in-process: exit code 2 and one paragraph for user mistakes, never a traceback."""

from __future__ import annotations

import json

import gaitstack
import pytest
import typer
from gaitstack.cli import main


def run_cli(args, capsys):
    code = main(args)
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture
def manifest_file(tmp_path, testbot, manifest_text):
    path = tmp_path / "m.toml"
    path.write_text(manifest_text(duration=0.5))
    return path


def test_run_prints_run_folder(manifest_file, tmp_path, capsys):
    code, out, _ = run_cli(["run", str(manifest_file), "--out", str(tmp_path / "out"), "-q"], capsys)
    assert code == 0
    assert "run folder:" in out and (tmp_path / "out" / "metrics.json").is_file()
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert metrics["duration_s"] == pytest.approx(0.5, abs=0.003)


def test_run_set_override(manifest_file, tmp_path, capsys):
    code, _, _ = run_cli(
        ["run", str(manifest_file), "--out", str(tmp_path / "o"), "--set", "task.params.duration=0.2"], capsys
    )
    assert code == 0
    assert json.loads((tmp_path / "o" / "metrics.json").read_text())["duration_s"] == pytest.approx(0.2, abs=0.003)


@pytest.mark.parametrize(
    "edit,expected",
    [
        (lambda t: t.replace('name = "pd-hold"', 'name = "pd-hlod"'), "Did you mean 'pd-hold'"),
        (lambda t: t.replace("duration = 0.5", 'duration = "x"'), "task.params.duration"),
        (lambda t: t + "\n[run]\nvideoo = true\n", "unknown key 'videoo'"),
        (lambda t: t + "\n[robot\n", "malformed TOML"),
        (lambda t: t.replace('name = "testbot"', 'name = "testbto"'), "Did you mean 'testbot'"),
    ],
)
def test_user_errors_exit_2_without_traceback(manifest_file, capsys, edit, expected):
    manifest_file.write_text(edit(manifest_file.read_text()))
    for command in ("validate", "run"):
        code, out, err = run_cli([command, str(manifest_file)], capsys)
        assert code == 2
        text = " ".join(err.split())
        assert expected in text and "Traceback" not in err + out


def test_missing_manifest_file(tmp_path, capsys):
    code, _, err = run_cli(["run", str(tmp_path / "missing.toml")], capsys)
    assert code == 2 and "does not exist" in err


def test_validate_plugins_components_schema(manifest_file, capsys, tmp_path):
    assert run_cli(["validate", str(manifest_file)], capsys)[0] == 0
    code, out, _ = run_cli(["plugins", "--json"], capsys)
    assert code == 0
    plugins = {p["name"]: p for p in json.loads(out)}
    assert plugins["builtins"]["status"] == "loaded" and "gaitstack_controllers" in plugins["builtins"]["hooks"]
    code, out, _ = run_cli(["components", "controllers", "--json"], capsys)
    listing = json.loads(out)["controllers"]
    pd = next(c for c in listing if c["name"] == "pd-hold")
    assert pd["provider"] == "gaitstack" and {p["name"] for p in pd["params"]} >= {"pose", "ramp_time"}
    code, _, err = run_cli(["components", "controlers"], capsys)
    assert code == 2 and "Did you mean 'controllers'" in " ".join(err.split())
    assert run_cli(["schema", "--out", str(tmp_path / "s.json")], capsys)[0] == 0
    assert json.loads((tmp_path / "s.json").read_text())["title"] == "gaitstack manifest"


def test_plugin_adds_a_subcommand(register_plugin, capsys):
    class CliPlugin:
        @gaitstack.hookimpl
        def gaitstack_cli(self, app: typer.Typer):
            @app.command("hello-test")
            def hello(name: str = "world") -> None:
                typer.echo(f"hello {name}")

    register_plugin(CliPlugin(), "cli-plugin")
    code, out, _ = run_cli(["hello-test", "--name", "gait"], capsys)
    assert code == 0 and out.strip() == "hello gait"


def test_robot_file_that_does_not_compile_exits_2(register_plugin, testbot_folder, tmp_path, manifest_text, capsys):
    broken = tmp_path / "brokenbot"
    broken.mkdir()
    for name in ("robot.toml", "README.md"):
        (broken / name).write_text((testbot_folder / name).read_text())
    (broken / "testbot.xml").write_text(
        "<mujoco><worldbody><body name='base'><joint type='ball'/><geom size='x'/></body></worldbody></mujoco>"
    )

    class BrokenRobot:
        @gaitstack.hookimpl
        def gaitstack_robots(self):
            yield gaitstack.RobotSpec("brokenbot", "does not compile", broken)

    register_plugin(BrokenRobot(), "brokenbot-plugin")
    path = tmp_path / "m.toml"
    path.write_text(manifest_text().replace('name = "testbot"', 'name = "brokenbot"'))
    code, out, err = run_cli(["run", str(path)], capsys)
    assert code == 2 and "MJCF does not compile" in " ".join(err.split()) and "Traceback" not in err + out


def test_error_messages_keep_units_in_brackets(manifest_file, capsys):
    manifest_file.write_text(manifest_file.read_text().replace("duration = 0.5", "duration = -1.0"))
    code, _, err = run_cli(["validate", str(manifest_file)], capsys)
    assert code == 2 and "task.params.duration" in err and "greater than 0" in err


@pytest.mark.parametrize("args", [["run"], ["no-such-command"], ["validate", "x.toml", "--bogus"]])
def test_usage_errors_exit_2_without_traceback(args, capsys):
    code, out, err = run_cli(args, capsys)
    assert code == 2 and "Traceback" not in out + err and err.strip()


def test_run_folder_records_what_ran_and_its_manifest_reproduces_the_run(manifest_file, tmp_path, capsys):
    import json
    import tomllib

    first, second = tmp_path / "first", tmp_path / "second"
    args = ["run", str(manifest_file), "--out", str(first), "--set", "task.params.duration=0.3", "-q"]
    assert run_cli(args, capsys)[0] == 0
    effective = tomllib.loads((first / "manifest.toml").read_text())
    assert effective["task"]["params"]["duration"] == 0.3  # the override, not the file's 0.5
    assert tomllib.loads((first / "manifest.original.toml").read_text())["task"]["params"]["duration"] == 0.5
    record = json.loads((first / "run.json").read_text())
    assert record["overrides"] == {"task.params.duration": 0.3} and "--set" in record["command"]
    assert any(p["name"] == "builtins" and p["version"] for p in record["plugins"])
    assert run_cli(["run", str(first / "manifest.toml"), "--out", str(second), "-q"], capsys)[0] == 0
    timing = {"realtime_factor", "wall_time_s"}
    a, b = (json.loads((d / "metrics.json").read_text()) for d in (first, second))
    assert {k: v for k, v in a.items() if k not in timing} == {k: v for k, v in b.items() if k not in timing}
    assert a["duration_s"] == pytest.approx(0.3, abs=0.01)


def test_out_folder_is_locked_and_must_be_a_run_folder(manifest_file, tmp_path, capsys):
    from gaitstack.run_lock import exclusive

    busy = tmp_path / "busy"
    with exclusive(busy):  # another process writing it (flock conflicts across open file descriptions)
        code, _, err = run_cli(["run", str(manifest_file), "--out", str(busy), "-q"], capsys)
        assert code == 2 and "another gaitstack process" in " ".join(err.split())
    assert run_cli(["run", str(manifest_file), "--out", str(busy), "-q"], capsys)[0] == 0  # free again
    a_file = tmp_path / "notes.txt"
    a_file.write_text("mine")
    code, _, err = run_cli(["run", str(manifest_file), "--out", str(a_file), "-q"], capsys)
    assert code == 2 and "is a file, not a run folder" in " ".join(err.split())
    other = tmp_path / "photos"
    other.mkdir()
    (other / "cat.jpg").write_bytes(b"\xff")
    code, _, err = run_cli(["run", str(manifest_file), "--out", str(other), "-q"], capsys)
    assert code == 2 and "not a gaitstack run" in " ".join(err.split())
    assert sorted(p.name for p in other.iterdir()) == ["cat.jpg"]  # nothing written


@pytest.mark.parametrize("command", [[], ["run"], ["validate"], ["components"], ["plugins"]])
def test_help_pages_show_no_type_tags_on_flags(command, capsys):
    code, out, _ = run_cli([*command, "--help"], capsys)
    assert code == 0 and "--help" in out
    assert "<bool>" not in out
    if command == ["run"]:
        assert "KEY=VALUE" in out and "<list[str]>" not in out


def test_version_flag(capsys):
    code, out, _ = run_cli(["--version"], capsys)
    assert code == 0 and gaitstack.__version__ in out
