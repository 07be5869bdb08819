"""Manifests: TOML files that name registered components, validated in two phases.

Phase 1 validates the skeleton (sections, names, run settings) with ``extra="forbid"``.
Phase 2 looks every component up in the registry and validates its ``params`` against the
component's own ``Params`` model. Every failure is a :class:`~gaitstack.errors.ManifestError` that
says where (``controller.params.kp``), what, what exists and the nearest match.

Example::

    name = "a1-stand"
    seed = 0
    [robot]
    name = "a1"
    [world]
    terrain = [{ name = "flat", params = { friction = 0.8 } }]
    [controller]
    name = "pd-hold"
    [task]
    name = "stand"
    params = { duration = 5.0 }
    [run]
    physics_dt = 0.001
    control_dt = 0.002
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model, model_validator

from gaitstack.component_refs import ComponentRef, resolve_component_refs
from gaitstack.data_paths import expand_data_paths
from gaitstack.errors import ManifestError
from gaitstack.params_errors import params_error
from gaitstack.registry import Registry, get_registry
from gaitstack.specs import Params
from gaitstack.text_files import read_utf8

SECTION_KINDS = {"robot": "robots", "controller": "controllers", "task": "tasks"}


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class WorldSection(_Strict):
    terrain: list[ComponentRef] = Field(
        default_factory=lambda: [ComponentRef(name="flat")], description="terrain features, composed in order"
    )


class SensorEntry(_Strict):
    name: str = Field(..., description="registered sensor (gaitstack components sensors)")
    id: str | None = Field(
        None,
        pattern=r"^[a-z][a-z0-9_-]*$",
        description="key of its readings in ControlContext.sensors and of its run-folder file; default the name",
    )
    params: dict[str, Any] = Field(default_factory=dict, description="the sensor's parameters")


class RunSection(_Strict):
    physics_dt: float = Field(0.001, gt=0, le=0.05, description="physics step [s]")
    control_dt: float = Field(0.002, gt=0, le=1.0, description="control period [s], a multiple of physics_dt")
    detect_falls: bool = Field(True, description="end the run when the robot falls")
    video: bool = Field(False, description="render an MP4 offscreen")
    video_fps: int = Field(30, ge=1, le=120, description="video frame rate [1/s]")
    video_size: tuple[Annotated[int, Field(ge=16, le=4096)], Annotated[int, Field(ge=16, le=4096)]] = Field(
        (640, 480), description="video (width, height) [px], 16-4096 each"
    )
    plots: bool = Field(True, description="write PNG plots into the run folder")

    @model_validator(mode="after")
    def _whole_steps(self) -> RunSection:
        ratio = self.control_dt / self.physics_dt
        if abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(
                f"control_dt ({self.control_dt} s) must be a whole multiple of physics_dt "
                f"({self.physics_dt} s); for example physics_dt = 0.001 and control_dt = 0.002"
            )
        return self


class ManifestModel(_Strict):
    """The manifest skeleton (phase 1)."""

    name: str = Field(
        ...,
        pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$",
        max_length=100,
        description="run name, used for the run folder (at most 100 characters)",
    )
    description: str = ""
    seed: int = Field(0, ge=0, lt=2**63, description="seed of every random number generator of the run")
    robot: ComponentRef
    world: WorldSection = Field(default_factory=WorldSection)
    controller: ComponentRef
    task: ComponentRef
    run: RunSection = Field(default_factory=lambda: RunSection())
    sensors: list[SensorEntry] = Field(default_factory=list, description="sensors read during the run")

    @model_validator(mode="after")
    def _unique_sensor_ids(self) -> ManifestModel:
        ids = [entry.id or entry.name for entry in self.sensors]
        twice = sorted({i for i in ids if ids.count(i) > 1})
        if twice:
            raise ValueError(f"sensor ids must be unique, {twice} appear twice: give each an 'id'")
        return self


@dataclass(frozen=True)
class ResolvedComponent:
    """A component after phase 2: its spec and its validated params."""

    where: str
    spec: Any
    params: Params


@dataclass(frozen=True)
class Manifest:
    """A fully validated manifest."""

    model: ManifestModel
    robot: ResolvedComponent
    terrains: tuple[ResolvedComponent, ...]
    controller: ResolvedComponent
    task: ResolvedComponent
    source: Path | None
    text: str
    raw: dict = field(default_factory=dict)  # the parsed manifest after overrides, before ${GAITSTACK_DATA}
    overrides: dict = field(default_factory=dict)  # the dotted-key overrides applied to ``text``
    sensors: tuple[tuple[str, ResolvedComponent], ...] = ()  # (id, sensor) in manifest order

    @property
    def name(self) -> str:
        return self.model.name

    @property
    def run(self) -> RunSection:
        return self.model.run


def _raise_validation(exc: ValidationError, prefix: str, model: type[BaseModel], source: str) -> None:
    """Turn pydantic's first error into a ManifestError with where / what / choices."""
    raise params_error(exc, prefix, model, source) from None


def parse_toml(text: str, source: str = "manifest") -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ManifestError(f"malformed TOML: {exc}", where=source, fix="Check the line named above") from None
    except RecursionError:
        raise ManifestError(
            "arrays or tables nested too deeply to read", where=source, fix="A manifest nests a few levels at most"
        ) from None


def validate_manifest(
    raw: dict[str, Any],
    *,
    source: str = "manifest",
    registry: Registry | None = None,
    text: str = "",
    path: Path | None = None,
    overrides: dict[str, Any] | None = None,
) -> Manifest:
    """Validate a parsed manifest in two phases; raise ManifestError on the first problem."""
    registry = registry or get_registry()
    given = raw
    raw = expand_data_paths(raw, source)
    try:
        skeleton = ManifestModel.model_validate(raw)
    except ValidationError as exc:
        _raise_validation(exc, "", ManifestModel, source)
        raise  # unreachable

    def resolve(kind: str, ref: ComponentRef, where: str) -> ResolvedComponent:
        spec = registry.get(kind, ref.name, where=f"{source}: {where}.name")
        try:
            params = spec.params.model_validate(ref.params)
        except ValidationError as exc:
            _raise_validation(exc, f"{where}.params", spec.params, source)
            raise
        resolve_component_refs(params, f"{source}: {where}.params", registry)
        return ResolvedComponent(where, spec, params)

    from gaitstack.errors import RegistryError

    try:
        robot = resolve("robots", skeleton.robot, "robot")
        terrains = tuple(
            resolve("terrains", ref, f"world.terrain[{i}]") for i, ref in enumerate(skeleton.world.terrain)
        )
        controller = resolve("controllers", skeleton.controller, "controller")
        task = resolve("tasks", skeleton.task, "task")
        sensors = tuple(
            (
                entry.id or entry.name,
                resolve("sensors", ComponentRef(name=entry.name, params=entry.params), f"sensors[{i}]"),
            )
            for i, entry in enumerate(skeleton.sensors)
        )
    except RegistryError as exc:
        raise ManifestError(
            exc.what, where=exc.where, choices=exc.choices, got=exc.got, provider=exc.provider, fix=exc.fix
        ) from None
    _check_run_length(task, skeleton.run.control_dt, source)
    return Manifest(
        skeleton, robot, terrains, controller, task, path, text, given, dict(overrides or {}), sensors=sensors
    )


def _check_run_length(task: ResolvedComponent, control_dt: float, source: str) -> None:
    """A task's duration fits the run loop's tick budget (the run loop checks it again)."""
    from gaitstack.sim.limits import MAX_TICKS

    duration = getattr(task.params, "duration", None)
    if isinstance(duration, (int, float)) and duration / control_dt > MAX_TICKS:
        raise ManifestError(
            f"duration {duration} s is {duration / control_dt:.3g} ticks at control_dt {control_dt} s; "
            f"a run takes at most {MAX_TICKS:.0e}",
            where=f"{source}: task.params.duration",
            fix=f"Run at most {MAX_TICKS * control_dt:.0f} s",
        )


def load_manifest(path: str | Path, *, registry: Registry | None = None) -> Manifest:
    """Read and validate a manifest file."""
    path = Path(path)
    if path.is_dir():
        found = sorted(p.name for p in path.glob("*.toml"))
        raise ManifestError(
            f"'{path}' is a folder, not a manifest file",
            where=str(path),
            choices=found or None,
            fix="Name one of its .toml files" if found else "Name a manifest .toml file",
        )
    if path.exists() and not path.is_file():
        raise ManifestError(
            f"'{path}' is not a regular file (a device, pipe or socket)",
            where=str(path),
            fix="Name a manifest .toml file",
        )
    if not path.is_file():
        raise ManifestError(
            f"manifest file '{path}' does not exist",
            where=str(path),
            fix="Check the path; example manifests are in integration/manifests/",
        )
    text = read_utf8(path, "manifest")
    raw = parse_toml(text, source=str(path))
    return validate_manifest(raw, source=str(path), registry=registry, text=text, path=path)


def loads_manifest(text: str, *, registry: Registry | None = None, source: str = "manifest") -> Manifest:
    """Validate a manifest given as TOML text."""
    return validate_manifest(parse_toml(text, source), source=source, registry=registry, text=text)


def manifest_json_schema(registry: Registry | None = None) -> dict[str, Any]:
    """JSON Schema of manifests for the installed plugins: each component section is a union
    over the registered components, discriminated by ``name``, with that component's params."""
    registry = registry or get_registry()

    def union(kind: str, label: str) -> Any:
        members = []
        for name, spec in sorted(registry.specs(kind).items()):
            params_model = spec.params
            required = any(f.is_required() for f in params_model.model_fields.values())
            member = create_model(
                f"{label}_{name.replace('-', '_')}",
                __config__=ConfigDict(extra="forbid", title=f"{label} '{name}' ({spec.provider})"),
                name=(Literal[name], Field(..., description=spec.summary)),  # type: ignore[arg-type]
                params=(params_model, ... if required else Field(default_factory=params_model)),
            )
            members.append(member)
        if not members:
            return ComponentRef
        from typing import Annotated, Union

        return Annotated[Union[tuple(members)], Field(discriminator="name")]  # noqa: UP007 (a runtime union of a tuple)

    robot_t, terrain_t = union("robots", "Robot"), union("terrains", "Terrain")
    controller_t, task_t = union("controllers", "Controller"), union("tasks", "Task")
    world = create_model(
        "World",
        __config__=ConfigDict(extra="forbid"),
        terrain=(list[terrain_t], Field(default_factory=list)),  # type: ignore[valid-type]
    )
    schema_model = create_model(
        "GaitstackManifest",
        __config__=ConfigDict(extra="forbid", title="gaitstack manifest"),
        name=(str, ...),
        description=(str, ""),
        seed=(int, 0),
        robot=(robot_t, ...),
        world=(world, Field(default_factory=world)),
        controller=(controller_t, ...),
        task=(task_t, ...),
        run=(RunSection, Field(default_factory=lambda: RunSection())),
    )
    schema = schema_model.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    return schema
