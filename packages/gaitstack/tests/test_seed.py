"""The manifest seed seeds every generator of a run: the same manifest and seed give identical
metrics and recordings; another seed changes what is random (here the rough ground)."""

from __future__ import annotations

import gaitstack
import numpy as np
from gaitstack import ControlContext

ROUGH = (
    '[{ name = "flat" }, { name = "heightfield", params = { mode = "rough", amplitude = 0.02, size = [2.0, 2.0] } }]'
)


def _run(manifest_text, seed: int):
    text = manifest_text(terrain=ROUGH, duration=0.5).replace('name = "test"', f'name = "test"\nseed = {seed}')
    result = gaitstack.build(gaitstack.loads_manifest(text)).run(write=False)
    metrics = {k: v for k, v in result.metrics.items() if k not in ("realtime_factor", "wall_time_s")}
    return metrics, result.recording


def test_same_manifest_and_seed_give_identical_metrics(testbot, manifest_text):
    (m1, r1), (m2, r2) = _run(manifest_text, 3), _run(manifest_text, 3)
    assert m1 == m2
    assert np.array_equal(r1.base_pos, r2.base_pos) and np.array_equal(r1.q, r2.q)
    _, r3 = _run(manifest_text, 4)
    assert not np.array_equal(r1.base_pos, r3.base_pos)  # the rough ground is drawn from the seed


def test_context_streams_are_reproducible_and_independent():
    a = ControlContext(None, None, 0.001, 0.002, seed=7)
    b = ControlContext(None, None, 0.001, 0.002, seed=7)
    assert np.array_equal(a.rng("task").random(4), b.rng("task").random(4))
    assert not np.array_equal(a.rng("task").random(4), a.rng("planner").random(4))
    assert not np.array_equal(
        a.rng("task").random(4), ControlContext(None, None, 0.001, 0.002, seed=8).rng("task").random(4)
    )
