"""A simulation that blows up is a failed run: the loop stops, metrics.json says diverged with the
reason, success is false, and the CLI exits non-zero (3)."""

from __future__ import annotations

import json
import math

import gaitstack
import numpy as np
import pytest
from gaitstack.cli import EXIT_DIVERGED, main
from pydantic import Field


class PushParams(gaitstack.Params):
    model_config = gaitstack.Params.model_config | {"allow_inf_nan": True}  # this test wants a NaN push
    duration: float = 1.0
    force: float = Field(float("nan"), description="[N]; NaN or huge: a push that breaks the simulation")


class BadPush(gaitstack.Task):
    def __init__(self, p: PushParams):
        self.duration, self.force = p.duration, p.force

    def command(self, state):
        return gaitstack.VelocityCommand()

    def disturbance(self, state):
        return np.array([self.force, 0, 0, 0, 0, 0]) if state.t >= 0.2 else None

    def evaluate(self, recording, fell, metrics):
        return {"success": True}  # the task itself would call it a success


class BadPushPlugin:
    @gaitstack.hookimpl
    def gaitstack_tasks(self):
        yield gaitstack.TaskSpec("bad-push", "test", factory=BadPush, params=PushParams)


@pytest.mark.parametrize("force", ["nan", "1e30"])
def test_diverged_run_fails_and_says_why(register_plugin, testbot, manifest_text, tmp_path, capsys, force):
    register_plugin(BadPushPlugin(), "bad-push-plugin")
    text = manifest_text(task="bad-push").replace("params = { duration = 1.0 }", f"params = {{ force = {force} }}")
    path = tmp_path / "m.toml"
    path.write_text(text.replace("force = nan", "force = nan").replace("[run]", "[run]"))
    code = main(["run", str(path), "--out", str(tmp_path / "run"), "-q"])
    err = " ".join(capsys.readouterr().err.split())
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert code == EXIT_DIVERGED and "the simulation diverged" in err, (err, metrics)
    assert metrics["diverged"] is True and metrics["success"] is False
    assert "unstable simulation" in metrics["diverge_reason"] or "non-finite" in metrics["diverge_reason"]
    assert metrics["duration_s"] < 0.3  # stopped where it blew up, not at the end of the asked second
    assert all(v is None or not isinstance(v, float) or math.isfinite(v) for v in metrics.values())


def test_a_healthy_run_is_not_diverged(testbot, manifest_text):
    result = gaitstack.build(gaitstack.loads_manifest(manifest_text(duration=0.3))).run(write=False)
    assert result.metrics["diverged"] is False and result.metrics["diverge_reason"] is None
