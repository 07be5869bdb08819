"""Conformance check: build and step every registered component.

Each kind is exercised the way a manifest would use it, on a short run:

* robots: :func:`gaitstack.robot_check.check_robot_folder` (compiles, limits, Pinocchio parity);
* terrains: the robot on flat ground plus the terrain, held by ``pd-hold``;
* controllers: the robot on flat ground under the ``stand`` task;
* tasks: the robot under ``pd-hold``; long-job tasks (:class:`gaitstack.job.Job`) are only built.

Runs last ``duration`` simulated seconds (a task's ``duration`` parameter is overridden). A
component whose parameters have required fields is checked only with ``params[(kind, name)]``
given, and otherwise reported as skipped. Every run must end without an exception, with finite
state and, for controllers, joint commands of the robot's shape (checked by the run loop).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from gaitstack import GaitstackError, Job, Stack, check_robot_folder, get_registry, validate_manifest


@dataclass(frozen=True)
class ConformanceResult:
    kind: str
    name: str
    provider: str
    status: str  # "passed" | "failed" | "skipped"
    detail: str = ""


@dataclass
class ConformanceReport:
    results: list[ConformanceResult] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return all(r.status != "failed" for r in self.results)

    def failed(self) -> list[ConformanceResult]:
        return [r for r in self.results if r.status == "failed"]

    def summary(self) -> str:
        return "\n".join(f"{r.status:7s} {r.kind}/{r.name} ({r.provider}) {r.detail}" for r in self.results)


def _needs_params(spec: Any) -> bool:
    return any(f.is_required() for f in spec.params.model_fields.values())


def _raw(robot: str, *, controller=("pd-hold", {}), task=("stand", {}), terrain=(("flat", {}),), duration=0.3) -> dict:
    task_name, task_params = task
    task_params = dict(task_params)
    spec = get_registry().get("tasks", task_name)
    if "duration" in spec.params.model_fields:
        task_params["duration"] = duration
    if "stand_time" in spec.params.model_fields:
        task_params.setdefault("stand_time", duration / 2)
    return {
        "name": f"conformance-{robot}",
        "robot": {"name": robot},
        "world": {"terrain": [{"name": n, "params": p} for n, p in terrain]},
        "controller": {"name": controller[0], "params": controller[1]},
        "task": {"name": task_name, "params": task_params},
    }


def _run(raw: dict) -> str:
    stack = Stack.from_manifest(validate_manifest(raw, source="conformance"))
    result = stack.run(write=False)
    rec = result.recording
    if rec.n < 2:
        return "the run recorded fewer than 2 ticks"
    for key in ("base_pos", "q", "qd", "tau"):
        if not np.all(np.isfinite(getattr(rec, key))):
            return f"non-finite {key} in the recording"
    return ""


def terrain_height_mismatch(
    robot: str, name: str, params: dict[str, Any], extent: float = 8.0, step: float = 0.2, tolerance: float = 0.02
) -> str:
    """Compare the terrain's ``height_at`` (through the world's ``ground_height``) with ray casts
    straight down onto the geometry it built, on a grid over [-extent, extent]^2 [m] with the robot
    moved out of the way. Returns a description of the mismatch, or "" when at least 98 % of the
    points agree within ``tolerance`` [m] (edges of steps and walls may fall between)."""
    import mujoco
    from gaitstack import RobotDescription, build_world, get_registry

    registry = get_registry()
    robot_desc = RobotDescription.from_folder(registry.get("robots", robot).folder)
    spec = registry.get("terrains", name)
    flat = registry.get("terrains", "flat")
    world = build_world(
        robot_desc, [("flat", flat.factory(flat.params())), (name, spec.factory(spec.params.model_validate(params)))]
    )
    data = world.make_data()
    adr = world.indices.base_qpos
    data.qpos[adr : adr + 3] = (1e4, 1e4, 1.0)  # the robot away from every ray
    mujoco.mj_forward(world.model, data)
    axis = np.arange(-extent, extent + 1e-9, step)
    top, geomid = 50.0, np.zeros(1, dtype=np.int32)
    bad, worst, n = 0, (0.0, 0.0, 0.0, 0.0, 0.0), 0
    for x in axis:
        for y in axis:
            dist = mujoco.mj_ray(
                world.model, data, np.array([x, y, top]), np.array([0.0, 0.0, -1.0]), None, 1, -1, geomid
            )
            if dist < 0:
                continue
            n += 1
            hit, claimed = top - dist, world.ground_height(float(x), float(y))
            err = abs(hit - claimed)
            if err > tolerance:
                bad += 1
                if err > worst[0]:
                    worst = (err, x, y, claimed, hit)
    if n and bad > 0.02 * n:
        err, x, y, claimed, hit = worst
        return (
            f"height_at disagrees with the built geometry at {bad} of {n} points (> {tolerance * 100:.0f} cm); "
            f"worst at (x, y) = ({x:.2f}, {y:.2f}) m: height_at {claimed:.3f} m, ray cast {hit:.3f} m"
        )
    return ""


def check_component(
    kind: str, name: str, *, robot: str = "a1", params: dict[str, Any] | None = None, duration: float = 0.3
) -> ConformanceResult:
    """Build and step one component; never raises for the component's own failures."""
    registry = get_registry()
    spec = registry.get(kind, name)
    plural = {"robot": "robots", "terrain": "terrains", "controller": "controllers", "task": "tasks"}.get(kind, kind)
    if plural != "robots" and params is None and _needs_params(spec):
        return ConformanceResult(plural, name, spec.provider, "skipped", "required parameters and none given")
    params = params or {}
    try:
        if plural == "robots":
            problems = check_robot_folder(spec.folder)
            detail = "; ".join(problems)
        elif plural == "terrains":
            detail = _run(_raw(robot, terrain=(("flat", {}), (name, params)), duration=duration))
            detail = detail or terrain_height_mismatch(robot, name, params)
        elif plural == "controllers":
            detail = _run(_raw(robot, controller=(name, params), duration=duration))
        elif plural == "tasks" and isinstance(spec.factory, type) and issubclass(spec.factory, Job):
            # a long job (training, evolution, tuning) takes minutes to hours: built, not run
            job = spec.factory(spec.params.model_validate(params))
            detail = "" if isinstance(job, Job) else f"factory returned {type(job).__name__}, not a Job"
        elif plural == "tasks":
            detail = _run(_raw(robot, task=(name, params), duration=duration))
        else:
            return ConformanceResult(plural, name, spec.provider, "skipped", f"no check for kind '{plural}'")
    except GaitstackError as exc:
        detail = exc.message
    except Exception as exc:  # the check reports every failure rather than stopping at the first
        detail = f"{type(exc).__name__}: {exc}"
    return ConformanceResult(plural, name, spec.provider, "failed" if detail else "passed", detail)


def check_components(
    *,
    robot: str = "a1",
    kinds: Iterable[str] = ("robots", "terrains", "controllers", "tasks"),
    params: dict[tuple[str, str], dict[str, Any]] | None = None,
    only_providers: set[str] | None = None,
    duration: float = 0.3,
    robots: dict[tuple[str, str], str] | None = None,
) -> ConformanceReport:
    """Check every registered component of ``kinds`` (optionally only those of some providers).
    ``robots`` names another robot for components made for one (``{("controllers", "rhex-clock"): "rhex"}``)."""
    params = params or {}
    robots = robots or {}
    report = ConformanceReport()
    registry = get_registry()
    for kind in kinds:
        for name, spec in sorted(registry.specs(kind).items()):
            if only_providers is not None and spec.provider not in only_providers:
                continue
            report.results.append(
                check_component(
                    kind,
                    name,
                    robot=robots.get((kind, name), robot),
                    params=params.get((kind, name)),
                    duration=duration,
                )
            )
    return report
