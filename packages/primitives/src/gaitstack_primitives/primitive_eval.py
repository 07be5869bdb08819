"""``gaitstack eval MANIFEST``: replay a primitive over several episodes and score it.

Episode k runs the manifest with the initial heading drawn uniformly from +-``yaw_jitter`` rad
(seeded by the manifest seed and k), so the episodes differ. Per episode: fell, mean |vx error|
and |vy error| over the task's scored ticks, lateral drift (track-velocity's), the vx and yaw-rate errors
over 1 s windows (:func:`vx_error_over_windows`, :func:`yaw_rate_error_over_windows`) beside the per-tick
ones, and, when the
primitive has a reward machine, the share of 2 s windows whose contacts follow its automaton
(:mod:`.contact_windows`). Every episode lists the world's terrain features a robot geom touched
(``touched``, as ``<index>:<name>`` in manifest order: an overhead bar's or a wall's touch is a fault,
a ramp's is its footing) and, with ``cross_x``, whether the base passed ``x = cross_x`` [m] without
falling (``crossed``: a course crossed). The first episode's run folder (plots, optional video) is written to
``<out>/episode-0``; ``<out>/eval.json`` holds every episode and the summary.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import gaitstack
import numpy as np

from gaitstack_primitives.contact_windows import automaton_windows


def _machines_for(robot) -> list:
    from gaitstack import get_registry

    out = []
    for spec in get_registry().specs("reward_machines").values():
        machine = spec.factory(spec.params())
        if list(machine.propositions) == list(robot.foot_names):
            out.append(machine)
    return out


def _windows(n: int, control_dt: float, start_s: float, window_s: float) -> tuple[int, range]:
    """(ticks per window k, the windows' first ticks): whole windows of ``window_s`` from ``start_s`` + 1 s (past the
    standing phase and a settling second) to the end of a recording of n ticks."""
    k = max(int(round(window_s / control_dt)), 1)
    return k, range(int(round((start_s + 1.0) / control_dt)), n - k, k)


def yaw_rate_error_over_windows(recording, control_dt: float, start_s: float, window_s: float = 1.0) -> float:
    """Mean |heading change over a window / window - mean commanded yaw rate over it| [rad/s], windows of
    ``window_s`` from ``start_s`` + 1 s (past the standing phase and a settling second) to the end. A walking
    humanoid's pelvis yaws by +-0.1-0.2 rad within every step, so the instantaneous yaw-rate error measures that
    swing (0.8 rad/s for humanoid22's walk); over a second, the steps' swings cancel and the turn remains."""
    if recording.n == 0:
        return float("nan")
    yaw = np.unwrap(recording.rpy[:, 2])
    command = recording.command[:, 2]
    k, starts = _windows(recording.n, control_dt, start_s, window_s)
    errors = [abs((yaw[i + k] - yaw[i]) / (k * control_dt) - float(np.mean(command[i : i + k]))) for i in starts]
    return float(np.mean(errors)) if errors else float("nan")


def vx_error_over_windows(recording, control_dt: float, start_s: float, window_s: float = 1.0) -> float:
    """Mean |mean forward speed over a window - mean commanded vx over it| [m/s] (heading frame), windows as
    :func:`yaw_rate_error_over_windows`: a walk's speed rises and falls within every step (+-0.1-0.2 m/s for
    humanoid22), which the per-tick error counts and the windowed one averages out."""
    if recording.n == 0:
        return float("nan")
    vx, command = recording.heading_vel[:, 0], recording.command[:, 0]
    k, starts = _windows(recording.n, control_dt, start_s, window_s)
    errors = [abs(float(np.mean(vx[i : i + k]) - np.mean(command[i : i + k]))) for i in starts]
    return float(np.mean(errors)) if errors else float("nan")


def evaluate_manifest(
    manifest_path: Path,
    episodes: int = 20,
    out: Path | None = None,
    yaw_jitter: float = 0.1,
    video: bool = False,
    overrides: dict[str, Any] | None = None,
    cross_x: float | None = None,
) -> dict[str, Any]:
    base = gaitstack.load_manifest(manifest_path, overrides)
    out = out or Path("runs") / f"eval-{base.name}"
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(base.model.seed)
    rows = []
    machine = None
    machines: list | None = None
    for k in range(episodes):
        yaw = float(rng.uniform(-yaw_jitter, yaw_jitter))
        manifest = gaitstack.load_manifest(
            manifest_path, {**(overrides or {}), "robot.params.base_yaw": yaw, "run.video": video and k == 0}
        )
        stack = gaitstack.build(manifest)
        result = stack.run(out / "episode-0" if k == 0 else None, write=k == 0)
        m = result.metrics
        stand_s = float(getattr(stack.task.params, "stand_time", 0.0))
        row = {
            "episode": k,
            "base_yaw": yaw,
            "fell": m["fell"],
            "episode_s": result.recording.n * manifest.run.control_dt,  # the fall's time where it fell [s]
            "vx_error": m["mean_abs_error"]["vx"],
            "vy_error": m["mean_abs_error"]["vy"],
            "lateral_drift_m": m.get("lateral_drift_m"),
            "distance_m": m.get("distance_m"),
            "heading_change_rad": m.get("heading_change_rad"),
            "heading_turned_rad": m.get("heading_turned_rad"),
            "yaw_rate_error": m["mean_abs_error"]["yaw_rate"],
            "mean_vx": float(np.mean(result.recording.heading_vel[:, 0])) if result.recording.n else 0.0,
            # share of ticks with every foot off the ground (a run's flight phase; 0 for a walk)
            "flight_share": float(np.mean(~result.recording.foot_contact.any(axis=1))) if result.recording.n else 0.0,
        }
        features = [f"{i}:{name}" for i, (name, _) in enumerate(stack.world.terrains)]
        touched = result.recording.terrain_contact.any(axis=0) if result.recording.n else np.zeros(len(features), bool)
        row["touched"] = [f for f, hit in zip(features, touched, strict=True) if hit]
        if cross_x is not None:
            row["max_x_m"] = float(result.recording.base_pos[:, 0].max()) if result.recording.n else float("nan")
            row["crossed"] = bool(not m["fell"] and row["max_x_m"] >= cross_x)
        row["yaw_rate_error_1s"] = yaw_rate_error_over_windows(result.recording, manifest.run.control_dt, stand_s)
        row["vx_error_1s"] = vx_error_over_windows(result.recording, manifest.run.control_dt, stand_s)
        reference_q = result.recording.extra.get("reference_q")
        if reference_q:  # imitation primitives: RMS joint error to the reference they replay [rad]
            ref = np.asarray(reference_q, dtype=float)
            row["joint_rms_to_reference_rad"] = float(np.sqrt(np.mean((result.recording.q[: len(ref)] - ref) ** 2)))
        controller = stack.controller
        stand = stand_s + 1.0
        start = int(round(stand / manifest.run.control_dt))
        contacts = result.recording.foot_contact
        # every machine written for this robot's feet: which gait the contacts follow (ablations)
        if machines is None:  # the same robot every episode: compile its machines once
            machines = _machines_for(stack.world.robot)
        for other in machines:
            row[f"follow_share/{other.name}"] = automaton_windows(
                other, contacts, manifest.run.control_dt, start=start
            )["follow_share"]
        if getattr(controller, "vrm", None) is not None:
            machine = controller.vrm.machine
            row.update(automaton_windows(machine, contacts, manifest.run.control_dt, start=start))
        rows.append(row)
    summary = {
        "manifest": str(manifest_path),
        "episodes": episodes,
        "falls": int(sum(r["fell"] for r in rows)),
        # when the falls came (seconds into the episode, stand time included): early ones point at the start
        "fall_times_s": [round(r["episode_s"], 2) for r in rows if r["fell"]],
        "mean_vx_error": float(np.mean([r["vx_error"] for r in rows])),
        "max_vx_error": float(np.max([r["vx_error"] for r in rows])),
        "mean_vy_error": float(np.mean([r["vy_error"] for r in rows])),
        "mean_lateral_drift_m": float(np.mean([r["lateral_drift_m"] or 0.0 for r in rows])),
        "max_lateral_drift_m": float(np.max([r["lateral_drift_m"] or 0.0 for r in rows])),
        "mean_abs_heading_change_rad": float(np.mean([abs(r["heading_change_rad"] or 0.0) for r in rows])),
        "mean_heading_turned_rad": float(np.mean([r["heading_turned_rad"] or 0.0 for r in rows])),
        "mean_yaw_rate_error": float(np.mean([r["yaw_rate_error"] for r in rows])),
        # over the episodes that lasted a window past the settling second (a fall at once leaves none)
        **{
            f"mean_{key}": float(np.nanmean([r[key] for r in rows]))
            if any(np.isfinite(r[key]) for r in rows)
            else float("nan")
            for key in ("yaw_rate_error_1s", "vx_error_1s")
        },
        "mean_vx": float(np.mean([r["mean_vx"] for r in rows])),
        "mean_flight_share": float(np.mean([r["flight_share"] for r in rows])),
    }
    summary["touched_episodes"] = {f: sum(f in r["touched"] for r in rows) for f in features}
    if cross_x is not None:
        summary["cross_x_m"] = cross_x
        summary["crossed"] = int(sum(r["crossed"] for r in rows))
    if "joint_rms_to_reference_rad" in rows[0]:
        summary["mean_joint_rms_to_reference_rad"] = float(np.mean([r["joint_rms_to_reference_rad"] for r in rows]))
    for key in rows[0]:
        if key.startswith("follow_share/"):
            summary[key] = float(np.mean([r[key] for r in rows]))
    if machine is not None:
        summary["automaton"] = machine.name
        summary["follow_share"] = float(np.mean([r["follow_share"] for r in rows]))
        summary["min_follow_share"] = float(np.min([r["follow_share"] for r in rows]))
    (out / "eval.json").write_text(json.dumps({"summary": summary, "episodes": rows}, indent=1) + "\n")
    summary["out_dir"] = str(out)
    return summary


def evaluate_cases(
    manifest_path: Path,
    cases: dict[str, tuple[dict[str, Any], float | None]],
    episodes: int,
    results: Path,
    runs_prefix: str,
) -> list[tuple[str, dict[str, Any]]]:
    """:func:`evaluate_manifest` once per case (name -> (manifest overrides, cross_x or None)), in order: each
    case's run folder under ``runs/<runs_prefix>-<case>``, its eval.json copied to ``results/<case>/eval.json``,
    a progress line per case. Returns (case, summary) pairs, for a table per primitive."""
    import shutil

    rows = []
    for case, (overrides, cross_x) in cases.items():
        out = Path("runs") / f"{runs_prefix}-{case}"
        summary = evaluate_manifest(manifest_path, episodes, out, overrides=overrides, cross_x=cross_x)
        (results / case).mkdir(parents=True, exist_ok=True)
        shutil.copyfile(out / "eval.json", results / case / "eval.json")
        rows.append((case, summary))
        print(case, json.dumps({k: v for k, v in summary.items() if isinstance(v, (int, float))}), flush=True)
    return rows
