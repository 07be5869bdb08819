from __future__ import annotations

import copy
import tomllib

import pytest
from gaitstack.errors import GaitstackError, ManifestError
from gaitstack.manifest import (
    load_manifest,
    loads_manifest,
    manifest_json_schema,
    validate_manifest,
)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st


def test_valid_manifest_resolves_components(testbot, manifest_text):
    m = loads_manifest(manifest_text())
    assert m.robot.spec.name == "testbot"
    assert m.controller.spec.name == "pd-hold" and m.controller.params.pose == "stand"
    assert m.task.params.duration == 1.0
    assert [t.spec.name for t in m.terrains] == ["flat"]
    assert m.run.physics_dt == 0.001


def test_unknown_component_names_nearest(testbot, manifest_text):
    with pytest.raises(ManifestError) as info:
        loads_manifest(manifest_text(controller="pd-hodl"))
    msg = info.value.message
    assert "controller.name" in msg and "unknown controller 'pd-hodl'" in msg and "Did you mean 'pd-hold'" in msg


def test_wrong_parameter_type_says_where(testbot, manifest_text):
    text = manifest_text().replace("params = { duration = 1.0 }", 'params = { duration = "long" }')
    with pytest.raises(ManifestError) as info:
        loads_manifest(text)
    assert "task.params.duration" in info.value.message and "'long'" in info.value.message


def test_unknown_param_key_lists_valid_keys(testbot, manifest_text):
    text = manifest_text().replace("params = { duration = 1.0 }", "params = { duraton = 1.0 }")
    with pytest.raises(ManifestError) as info:
        loads_manifest(text)
    msg = info.value.message
    assert "task.params.duraton" in msg and "unknown key 'duraton'" in msg and "Did you mean 'duration'" in msg


def test_unknown_top_level_key(testbot, manifest_text):
    with pytest.raises(ManifestError, match="unknown key 'contoller'.*Did you mean 'controller'"):
        loads_manifest(manifest_text() + '\n[contoller]\nname = "x"\n')


def test_unknown_run_key(testbot, manifest_text):
    with pytest.raises(ManifestError, match="run.physic_dt: unknown key"):
        loads_manifest(manifest_text() + "\n[run]\nphysic_dt = 0.001\n")


def test_missing_file_and_malformed_toml(tmp_path):
    with pytest.raises(ManifestError, match="does not exist"):
        load_manifest(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 'x'\n[robot\n")
    with pytest.raises(ManifestError, match="malformed TOML"):
        load_manifest(bad)


def test_missing_required_section(testbot, manifest_text):
    raw = tomllib.loads(manifest_text())
    del raw["controller"]
    with pytest.raises(ManifestError, match="required key 'controller' is missing"):
        validate_manifest(raw)


def test_terrain_params_validated_with_index(testbot, manifest_text):
    text = manifest_text(terrain='[{ name = "flat" }, { name = "stairs", params = { count = 0 } }]')
    with pytest.raises(ManifestError, match=r"world.terrain\[1\].params.count"):
        loads_manifest(text)


def test_json_schema_covers_registered_components(testbot, manifest_text):
    schema = manifest_json_schema()
    text = str(schema)
    for name in ("pd-hold", "joint-replay", "stand", "track-velocity", "stairs", "heightfield", "testbot"):
        assert f"'{name}'" in text
    assert schema["additionalProperties"] is False
    assert set(schema["required"]) >= {"name", "robot", "controller", "task"}


# -- property test: mutated manifests give a clean error or validate, never another exception --------


PATHS = [
    ("name",),
    ("seed",),
    ("robot",),
    ("robot", "name"),
    ("world",),
    ("world", "terrain"),
    ("controller",),
    ("controller", "name"),
    ("controller", "params"),
    ("task",),
    ("task", "name"),
    ("task", "params"),
    ("task", "params", "duration"),
    ("run",),
    ("run", "control_dt"),
]
VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-10, 10),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
    st.lists(st.integers(), max_size=3),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=2),
    st.sampled_from(["pd-hold", "stand", "flat", "testbot", "track-velocity", "stairs"]),
)


def _mutate(raw: dict, path: tuple, action: str, value, key: str) -> dict:
    out = copy.deepcopy(raw)
    node = out
    for part in path[:-1]:
        node = node.setdefault(part, {}) if isinstance(node, dict) else node
        if not isinstance(node, dict):
            return out
    last = path[-1]
    if action == "delete":
        node.pop(last, None)
    elif action == "set":
        node[last] = value
    else:  # add an unknown key beside it
        node[key] = value
    return out


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    path=st.sampled_from(PATHS),
    action=st.sampled_from(["delete", "set", "add"]),
    value=VALUES,
    key=st.text(min_size=1, max_size=6),
)
def test_mutated_manifests_never_crash(testbot, manifest_text, path, action, value, key):
    base = tomllib.loads(manifest_text(extra="[run]\ncontrol_dt = 0.002"))
    raw = _mutate(base, path, action, value, key)
    try:
        validate_manifest(raw)
    except GaitstackError as exc:
        assert exc.message and "\n" not in exc.what


def test_data_variable_expands_in_manifest_paths_and_its_absence_is_named(
    testbot, manifest_text, monkeypatch, tmp_path
):
    from gaitstack.data_paths import DATA_VARIABLE

    extra = 'description = "${GAITSTACK_DATA}/maps/x.yaml"'
    text = manifest_text().replace('name = "test"', f'name = "test"\n{extra}')
    monkeypatch.delenv(DATA_VARIABLE, raising=False)
    with pytest.raises(ManifestError, match=r"description: .*GAITSTACK_DATA.*not set.*export GAITSTACK_DATA="):
        loads_manifest(text)
    monkeypatch.setenv(DATA_VARIABLE, str(tmp_path))
    assert loads_manifest(text).model.description == f"{tmp_path}/maps/x.yaml"


@pytest.mark.parametrize(
    "edit, message",
    [
        (("duration = 1.0", "duration = inf"), r"task\.params\.duration: Input should be a finite number"),
        (("duration = 1.0", "duration = nan"), r"task\.params\.duration: Input should be a finite number"),
        (('name = "test"', 'name = "test"\nseed = 100000000000000000000000000000'), r"seed: Input should be less than"),
    ],
)
def test_numbers_are_finite_and_bounded_at_validation(testbot, manifest_text, edit, message):
    with pytest.raises(ManifestError, match=message):
        loads_manifest(manifest_text().replace(*edit))


def test_step_ratio_is_checked_at_validation(testbot, manifest_text):
    text = manifest_text() + "[run]\nphysics_dt = 0.001\ncontrol_dt = 0.0025\n"
    with pytest.raises(ManifestError, match=r"run: control_dt \(0.0025 s\) must be a whole multiple of physics_dt"):
        loads_manifest(text)
