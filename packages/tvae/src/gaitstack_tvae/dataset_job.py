"""Task ``tvae-dataset``: the trajectory data factory as a long job (``gaitstack tvae dataset MANIFEST``).

Plans the data set (``trajectory_dataset``) lifted onto the robot (``robot_lift``), then replays
``replay`` trajectories of each gait on the robot in MuJoCo (``torque_replay``: planned torques + PD)
and records their falls and speed error in ``dataset.json`` under ``replay``.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
from gaitstack import Job, JobContext, RobotDescription

from gaitstack_tvae.body_from_robot import sagittal_body
from gaitstack_tvae.dataset_params import TrajectoryDatasetParams
from gaitstack_tvae.robot_lift import robot_lift
from gaitstack_tvae.torque_replay import TorqueReplay
from gaitstack_tvae.trajectory_dataset import GAIT_IDS, load_dataset, write_dataset


def replay_check(robot: RobotDescription, folder, per_gait: int, pose: np.ndarray) -> dict[str, dict[str, float]]:
    """Falls and speed error of ``per_gait`` trajectories of each gait (evenly spaced through the set)."""
    _, data = load_dataset(folder)
    replay = TorqueReplay(robot)
    dt = float(json.loads((folder / "dataset.json").read_text())["params"]["dt"])
    out = {}
    for gait, gid in GAIT_IDS.items():
        index = np.flatnonzero(data["gait"] == gid)
        if len(index) == 0 or per_gait == 0:
            continue
        chosen = index[np.linspace(0, len(index) - 1, min(per_gait, len(index))).astype(int)]
        runs = [replay.run(data["q"][i], data["qd"][i], data["tau"][i], data["base"][i], dt) for i in chosen]
        # the decoder's targets under the policy's torque law (PD toward the default pose): its ceiling
        law = [
            replay.run_law(data["q"][i], data["qd"][i], data["tau_policy"][i], data["base"][i], dt, pose)
            for i in chosen
        ]
        up = [r for r in runs if not r.fell]
        out[gait] = {
            "runs": len(runs),
            "falls": sum(r.fell for r in runs),
            "fall_share": sum(r.fell for r in runs) / len(runs),
            "vx_error": float(np.mean([abs(r.vx_mean - r.vx_plan) for r in up])) if up else float("nan"),
            "height_error": float(np.mean([r.height_error for r in up])) if up else float("nan"),
            "law_falls": sum(r.fell for r in law),
            "law_vx_error": float(np.mean([abs(r.vx_mean - r.vx_plan) for r in law if not r.fell] or [np.nan])),
        }
    return out


class TrajectoryDatasetJob(Job):
    def __init__(self, params: TrajectoryDatasetParams) -> None:
        self.p = params

    def run_job(self, context: JobContext) -> dict[str, Any]:
        p, manifest = self.p, context.manifest
        if context.budget is not None and context.budget < p.total:  # a quick run: the same mix, fewer
            share = p.trot_trajectories / p.total
            trot = round(context.budget * share)
            p = p.model_copy(update={"trot_trajectories": trot, "bound_trajectories": context.budget - trot})
        robot = RobotDescription.from_folder(manifest.robot.spec.folder)
        body = sagittal_body(robot)
        from gaitstack import console
        from rich.progress import Progress

        with Progress(console=console, transient=True, disable=not context.progress) as bar:
            task = bar.add_task(f"planning {p.total} trajectories", total=p.total)
            meta = write_dataset(
                p,
                body,
                robot.name,
                context.out_dir,
                context.resume,
                progress=lambda done, total: bar.update(task, completed=done),
                lift=robot_lift(robot, p.law_kp, p.law_kd, p.law_pose),
            )
        meta["replay"] = replay_check(robot, context.out_dir, p.replay, robot.pose(p.law_pose))
        (context.out_dir / "dataset.json").write_text(json.dumps(meta, indent=1))
        metrics: dict[str, Any] = {
            "name": manifest.name,
            "out_dir": str(context.out_dir),
            "trot": meta["trajectories"]["trot"],
            "bound": meta["trajectories"]["bound"],
            "unsolved": meta["unsolved"],
            "defect_median": meta["defect"]["median"],
            "defect_max": meta["defect"]["max"],
            "trajectories_per_s": meta["trajectories_per_s"] or 0.0,
        }
        for gait, r in meta["replay"].items():
            metrics[f"replay_{gait}_falls"] = f"{r['falls']}/{r['runs']}"
            metrics[f"replay_{gait}_vx_error"] = r["vx_error"]
            metrics[f"replay_{gait}_law_falls"] = f"{r['law_falls']}/{r['runs']}"
        return metrics
