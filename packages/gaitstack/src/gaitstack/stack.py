"""A stack: the components a manifest names, assembled and ready to run."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gaitstack.controller import Controller
from gaitstack.errors import GaitstackError
from gaitstack.manifest import Manifest
from gaitstack.plugin_manager import get_plugin_manager
from gaitstack.robot import RobotDescription
from gaitstack.sim.metrics import core_metrics
from gaitstack.sim.recorder import Recording
from gaitstack.sim.run_loop import run_loop, steps_per_tick
from gaitstack.task import Task
from gaitstack.world.builder import World, build_world


@dataclass
class RunResult:
    """What a run leaves: metrics (as in metrics.json), the recording and the run folder."""

    metrics: dict[str, Any]
    recording: Recording
    run_dir: Path | None
    files: dict[str, Path] = field(default_factory=dict)
    sensor_log: dict[str, list[dict[str, np.ndarray]]] = field(default_factory=dict)  # recorded readings by id

    @property
    def success(self) -> bool:
        return bool(self.metrics.get("success", False))

    @property
    def fell(self) -> bool:
        return bool(self.metrics.get("fell", False))


def _build(resolved: Any) -> Any:
    try:
        return resolved.spec.factory(resolved.params)
    except GaitstackError as exc:
        if exc.where is None:
            exc.where = resolved.where
        raise


@dataclass
class Stack:
    manifest: Manifest
    world: World
    controller: Controller
    task: Task
    sensors: list[tuple[str, Any]] = field(default_factory=list)  # (id, Sensor) in manifest order

    @classmethod
    def from_manifest(cls, manifest: Manifest) -> Stack:
        run = manifest.run
        steps_per_tick(run.physics_dt, run.control_dt)
        robot = RobotDescription.from_folder(manifest.robot.spec.folder)
        terrains = [(r.spec.name, _build(r)) for r in manifest.terrains]
        sensors = [(sensor_id, _build(r)) for sensor_id, r in manifest.sensors]
        world = build_world(
            robot,
            terrains,
            physics_dt=run.physics_dt,
            seed=manifest.model.seed,
            robot_params=manifest.robot.params,  # type: ignore[arg-type]
            sensors=sensors,
        )
        controller = _build(manifest.controller)
        task = _build(manifest.task)
        stack = cls(manifest, world, controller, task, sensors)
        get_plugin_manager().hook.gaitstack_stack_assembled(stack=stack)
        return stack

    def check(self) -> None:
        """Everything a run does before its first step, without stepping or writing: the world is
        compiled (in ``from_manifest``), and the controller and the task are reset on the start state,
        which loads their files (policies, maps) and checks them against the robot. ``gaitstack
        validate`` calls it, so that it refuses what ``run`` would."""
        from gaitstack.controller import ControlContext
        from gaitstack.sim.run_loop import start_components

        run = self.manifest.run
        context = ControlContext(self.world.robot, self.world, run.physics_dt, run.control_dt, self.manifest.model.seed)
        try:
            start_components(self.world, self.controller, self.task, context, self.world.make_data(), self.sensors)
        finally:
            for _, sensor in self.sensors:
                sensor.close()

    def run(
        self,
        out: Path | str | None = None,
        *,
        write: bool = True,
        progress: bool = False,
        runs_root: Path | str = "runs",
    ) -> RunResult:
        """Run once. ``write=False`` keeps everything in memory (sweeps); otherwise a run folder is
        written to ``out`` or ``runs_root/<name>-<time>/``, locked against a second writer."""
        if not write:
            return self._run(None, progress)
        from gaitstack.run_folder import new_run_dir
        from gaitstack.run_lock import check_out_folder, exclusive

        if out is not None:
            check_out_folder(Path(out))
        run_dir = new_run_dir(self.manifest.name, runs_root, out)
        with exclusive(run_dir):
            return self._run(run_dir, progress)

    def _run(self, run_dir: Path | None, progress: bool) -> RunResult:
        """The run itself; ``run_dir`` (already made and locked) receives the run folder, None keeps
        everything in memory."""
        from gaitstack.run_folder import write_metrics

        manifest, run = self.manifest, self.manifest.run
        write = run_dir is not None
        hook = get_plugin_manager().hook
        hook.gaitstack_before_run(stack=self, run_dir=run_dir)
        video = None
        if write and run.video:
            from gaitstack.video import VideoRecorder

            assert run_dir is not None
            video = VideoRecorder(self.world.model, run_dir / "video.mp4", run.video_fps, *run.video_size)
        bar = _ProgressBar(manifest.name, self.task.duration) if progress else None

        tick_info: dict[str, Any] = {}
        params = manifest.controller.params
        gait = getattr(params, "gait", None) or getattr(params, "name", None)
        controller_label = manifest.controller.spec.name + (f" ({gait})" if isinstance(gait, str) else "")

        def on_tick(k: int, n: int, data: Any) -> None:
            if video is not None:
                cmd = tick_info.get("command")
                label = (
                    f"cmd vx {cmd.vx:+.2f} vy {cmd.vy:+.2f} m/s, yaw rate {cmd.yaw_rate:+.2f} rad/s   "
                    if cmd is not None
                    else ""
                ) + controller_label
                video.maybe_capture(data, label)
            if bar is not None and k % 50 == 0:
                bar.update(data.time)

        try:
            loop = run_loop(
                self.world,
                self.controller,
                self.task,
                physics_dt=run.physics_dt,
                control_dt=run.control_dt,
                detect_falls=run.detect_falls,
                on_tick=on_tick if (video or bar) else None,
                seed=manifest.model.seed,
                tick_info=tick_info,
                sensors=self.sensors,
            )
        finally:
            if bar is not None:
                bar.close()
        rec = loop.recording
        metrics = core_metrics(rec, self.task.error_mask(rec), loop.fell, loop.wall_time_s)
        metrics["fall_reason"] = loop.fall_reason
        metrics["diverged"] = loop.diverged
        metrics["diverge_reason"] = loop.diverge_reason
        task_metrics = self.task.evaluate(rec, loop.fell, metrics)
        if "success" not in task_metrics:
            raise TypeError(f"task {manifest.task.spec.name!r} returned metrics without 'success'")
        metrics.update(task_metrics)
        metrics["success"] = bool(metrics["success"]) and not loop.fell and not loop.diverged
        if self.sensors:
            metrics["sensors"] = {
                sid: {"recorded": len(loop.sensor_log.get(sid, [])), **sensor.metrics()} for sid, sensor in self.sensors
            }
        controller_metrics = self.controller.metrics()
        if controller_metrics:
            metrics["controller"] = controller_metrics
        metrics["name"] = manifest.name
        metrics["robot"] = self.world.robot.name
        metrics["controller_name"] = manifest.controller.spec.name
        metrics["task_name"] = manifest.task.spec.name
        result = RunResult(metrics, rec, run_dir, sensor_log=loop.sensor_log)
        if run_dir is not None:
            result.files = self._write(run_dir, result, video)
            write_metrics(run_dir / "metrics.json", metrics)
            result.files["metrics"] = run_dir / "metrics.json"
        hook.gaitstack_after_run(stack=self, result=result)
        return result

    def _write(self, run_dir: Path, result: RunResult, video: Any) -> dict[str, Path]:
        files: dict[str, Path] = {}
        from gaitstack.run_folder import write_run_record

        files.update(write_run_record(run_dir, self.manifest))
        rec = result.recording
        rec.save(run_dir / "timeseries.npz")
        files["timeseries"] = run_dir / "timeseries.npz"
        for sensor_id, readings in result.sensor_log.items():
            if readings:  # sensors/<id>.npz: each array of the readings stacked along a first axis
                (run_dir / "sensors").mkdir(exist_ok=True)
                path = run_dir / "sensors" / f"{sensor_id}.npz"
                stacked: dict[str, Any] = {key: np.stack([r[key] for r in readings]) for key in readings[0]}
                np.savez_compressed(path, **stacked)
                files[f"sensor_{sensor_id}"] = path
        if self.manifest.run.plots and rec.n > 1:
            from gaitstack import plots

            ground = np.array([self.world.ground_height(x, y) for x, y in rec.base_pos[:, :2]])
            for key, fn, extra in (
                ("velocity", plots.plot_velocity, {}),
                ("base", plots.plot_base, {"ground": ground}),
                ("footfalls", plots.plot_footfalls, {}),
                ("torques", plots.plot_torques, {"limits": self.world.robot.torque_limits}),
            ):
                path = run_dir / f"{key}.png"
                fn(rec, path, **extra)
                files[key] = path
        if self.manifest.run.plots and rec.n > 1:
            files.update(self.controller.write_plots(rec, run_dir))
            files.update(self.task.write_plots(rec, run_dir))
        if video is not None:
            path = video.close()
            if path is not None:
                files["video"] = path
        return files


class _ProgressBar:
    """rich progress over simulated time."""

    def __init__(self, name: str, duration: float) -> None:
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        self._progress = Progress(
            TextColumn(f"[bold]{name}[/]"),
            BarColumn(),
            TextColumn("{task.completed:.1f}/{task.total:.1f} s sim"),
            TimeElapsedColumn(),
            transient=True,
        )
        self._progress.start()
        self._task = self._progress.add_task(name, total=duration)

    def update(self, t: float) -> None:
        self._progress.update(self._task, completed=t)

    def close(self) -> None:
        self._progress.stop()
