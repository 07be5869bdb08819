"""Task ``tvae-dataset``: the trajectory data factory as a long job (``gaitstack tvae dataset MANIFEST``)."""

from __future__ import annotations

from typing import Any

from gaitstack import Job, JobContext, RobotDescription

from gaitstack_tvae.body_from_robot import sagittal_body
from gaitstack_tvae.dataset_params import TrajectoryDatasetParams
from gaitstack_tvae.trajectory_dataset import write_dataset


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
            )
        return {
            "name": manifest.name,
            "out_dir": str(context.out_dir),
            "trot": meta["trajectories"]["trot"],
            "bound": meta["trajectories"]["bound"],
            "unsolved": meta["unsolved"],
            "defect_median": meta["defect"]["median"],
            "defect_max": meta["defect"]["max"],
            "trajectories_per_s": meta["trajectories_per_s"] or 0.0,
        }
