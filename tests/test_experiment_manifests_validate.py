"""Every manifest under ``experiments/`` still validates against the components' current parameters.

They are not run (trainings of hours, runs that resume committed states), but a renamed or removed parameter would
leave them refused at the first key: this catches it in the commit that renames it, not when someone resumes the
experiment.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from gaitstack import api

ROOT = Path(__file__).resolve().parents[1]
MANIFESTS = sorted((ROOT / "experiments").rglob("*.toml"))


def test_the_experiments_folder_has_manifests():
    assert len(MANIFESTS) > 20


@pytest.mark.parametrize("path", MANIFESTS, ids=lambda p: str(p.relative_to(ROOT / "experiments")))
def test_experiment_manifest_validates(path):
    manifest = api.load_manifest(path)
    assert manifest.model.name  # named, as every scenario is
