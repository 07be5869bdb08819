"""The versioned trajectory data set: trot and bound trajectories of a robot's sagittal body.

``write_dataset`` draws each trajectory's gait parameters and initial state (``TrajectoryDatasetParams``),
plans it (``trajectory_planner``, one QP object per gait, set up once), integrates every chunk's planned
forces exactly in one batched rollout, and writes ``<out>/chunks/chunk_NNNN.npz`` as it goes (a killed job
resumes at the first missing chunk: each chunk draws from (seed, chunk index) and plans on fresh QPs, so
the result is the same)
and at the end ``<out>/trajectories.npz`` with ``<out>/dataset.json``:

=================  =====================  =====================================================
array              shape                  what
=================  =====================  =====================================================
gait               (N,) int8              0 trot, 1 bound (``GAIT_IDS``)
spec               (N, 5) float32         speed [m/s], height [m], period [s], duty, clock phase [cycles]
states             (N, H + 1, 6) float32  [x, z, theta, xdot, zdot, thetadot], exact rollout
forces             (N, H, 2 n) float32    per foot (u_x, u_z) [m g], held over each step
footholds          (N, H, n) float32      x of each foot's foothold [m] (a swing foot: its hip's x)
contact            (N, H, n) bool         stance
defect             (N,) float32           max |QP state - exact rollout| [m or rad]
qp_iterations      (N,) int32             OSQP iterations of all successive QPs
solved             (N,) bool              the last QP solved (a trajectory that did not is kept but flagged)
q, qd              (N, H, J) float32      joint angles [rad] and rates [rad/s] (``robot_lift``; frame k
                                          at the start of step k)
tau                (N, H, J) float32      joint torques [N m] the planned forces ask for
tau_policy         (N, H, J) float32      the decoder's target under the policy's torque law (``robot_lift``)
proprio            (N, H, 23) float32     the proprioceptive frames (``robot_lift``)
base               (N, H, 6) float32      the trunk origin's x, z, pitch and their rates
=================  =====================  =====================================================

``dataset.json`` holds the format version, the robot and its body, every parameter, the counts, the
defect's distribution and the wall time (trajectories per second on this core).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from gaitstack import GaitstackError

from gaitstack_tvae.dataset_params import TrajectoryDatasetParams
from gaitstack_tvae.robot_lift import RobotLift, lift_trajectory
from gaitstack_tvae.sagittal_srb import SagittalBody, rollout
from gaitstack_tvae.trajectory_planner import TrajectorySpec, plan_trajectory
from gaitstack_tvae.trajectory_qp import SagittalTrajectoryQP

FORMAT = "gaitstack-tvae-trajectories/1"
GAIT_IDS = {"trot": 0, "bound": 1}
ARRAYS = ("gait", "spec", "states", "forces", "footholds", "contact", "defect", "qp_iterations", "solved")
LIFTED = ("q", "qd", "tau", "tau_policy", "proprio", "base")


def draw_specs(p: TrajectoryDatasetParams, first: int, count: int, rng: np.random.Generator) -> list[TrajectorySpec]:
    """Trajectories first .. first + count - 1 of the data set (the trot ones first, then the bound)."""
    out = []
    noise = np.asarray(p.initial_noise)
    for i in range(first, first + count):
        gait = "trot" if i < p.trot_trajectories else "bound"
        r = getattr(p, gait)
        speed, height = rng.uniform(*r.speed), rng.uniform(*p.height)
        period, duty, phase0 = rng.uniform(*r.period), rng.uniform(*r.duty), rng.random()
        s0 = np.array([0.0, height, 0.0, speed, 0.0, 0.0]) + rng.uniform(-1.0, 1.0, 6) * noise
        out.append(TrajectorySpec(gait, speed, height, period, duty, phase0, s0))
    return out


def plan_chunk(
    p: TrajectoryDatasetParams,
    body: SagittalBody,
    qps: dict[str, SagittalTrajectoryQP],
    index: int,
    lift: RobotLift | None = None,
) -> dict[str, np.ndarray]:
    """The arrays (module docstring) of chunk ``index``, with ``lift`` the robot's too."""
    first = index * p.chunk
    count = min(p.chunk, p.total - first)
    specs = draw_specs(p, first, count, np.random.default_rng([p.seed, index]))
    plans = [
        plan_trajectory(
            qps[s.gait], s, np.asarray(getattr(p, s.gait).q_weights, float), p.successive_qps, p.tol, exact=False
        )
        for s in specs
    ]
    forces = np.stack([t.forces for t in plans])
    footholds = np.stack([t.footholds for t in plans])
    states = rollout(body, np.stack([s.s0 for s in specs]), forces, footholds, p.dt)
    qp_states = np.stack([t.states for t in plans])
    lifted = {}
    if lift is not None:
        frames = [
            lift_trajectory(lift, body.hip_x, s, states[j], t.forces, t.contact, t.footholds, p.dt, p.clearance)
            for j, (s, t) in enumerate(zip(specs, plans, strict=True))
        ]
        lifted = {k: np.stack([f[k] for f in frames]).astype(np.float32) for k in LIFTED}
    return lifted | {
        "gait": np.array([GAIT_IDS[s.gait] for s in specs], np.int8),
        "spec": np.array([[s.speed, s.height, s.period, s.duty, s.phase0] for s in specs], np.float32),
        "states": states.astype(np.float32),
        "forces": forces.astype(np.float32),
        "footholds": footholds.astype(np.float32),
        "contact": np.stack([t.contact for t in plans]),
        "defect": np.abs(states[..., :3] - qp_states[..., :3]).max(axis=(1, 2)).astype(np.float32),
        "qp_iterations": np.array([t.qp_iterations for t in plans], np.int32),
        "solved": np.array([t.status == "solved" for t in plans]),
    }


def write_dataset(
    p: TrajectoryDatasetParams,
    body: SagittalBody,
    robot: str,
    out: Path,
    resume: bool = True,
    progress: Callable[[int, int], None] | None = None,
    lift: RobotLift | None = None,
) -> dict:
    """Plan the data set into ``out`` (module docstring); returns what ``dataset.json`` records."""
    chunks_dir = out / "chunks"
    chunks_dir.mkdir(parents=True, exist_ok=True)
    fingerprint = {"format": FORMAT, "robot": robot, "params": p.model_dump(mode="json"), "lifted": lift is not None}
    stamp = chunks_dir / "params.json"
    if resume and stamp.is_file() and json.loads(stamp.read_text()) != fingerprint:
        raise GaitstackError(
            f"'{chunks_dir}' holds chunks of a data set with other parameters",
            where=str(out),
            fix="Use another --out folder, or --fresh to start over",
        )
    if not resume:
        for old in chunks_dir.glob("chunk_*.npz"):
            old.unlink()
    stamp.write_text(json.dumps(fingerprint, indent=1))
    n_chunks = -(-p.total // p.chunk)
    planned_s, planned = 0.0, 0
    for index in range(n_chunks):
        path = chunks_dir / f"chunk_{index:04d}.npz"
        if not path.is_file():
            start = time.perf_counter()
            # fresh QPs per chunk: OSQP's warm starts make a solution depend on the trajectories before
            # it, so that a chunk planned again after a kill is the same only if it starts as fresh
            qps = {g: SagittalTrajectoryQP(body, p.horizon, p.dt, p.mu, p.u_max, p.r_weights) for g in GAIT_IDS}
            arrays = plan_chunk(p, body, qps, index, lift)
            planned_s += time.perf_counter() - start
            planned += len(arrays["gait"])
            tmp = path.with_suffix(".tmp.npz")
            np.savez(tmp, **arrays)
            tmp.replace(path)
        if progress is not None:
            progress(min((index + 1) * p.chunk, p.total), p.total)
    names = ARRAYS + (LIFTED if lift is not None else ())
    merged: dict[str, list[np.ndarray]] = {k: [] for k in names}
    for index in range(n_chunks):
        with np.load(chunks_dir / f"chunk_{index:04d}.npz") as z:
            for k in names:
                merged[k].append(z[k])
    data = {k: np.concatenate(v) for k, v in merged.items()}
    np.savez(out / "trajectories.npz", **data)
    defect = data["defect"].astype(float)
    meta = {
        "format": FORMAT,
        "robot": robot,
        "body": {
            "mass": body.mass,
            "inertia_yy": body.inertia_yy,
            "hip_x": body.hip_x.tolist(),
            "feet": list(body.feet),
        },
        "params": p.model_dump(mode="json"),
        "trajectories": {g: int((data["gait"] == i).sum()) for g, i in GAIT_IDS.items()},
        "unsolved": int((~data["solved"]).sum()),
        "motion_hours": float(p.total * p.duration / 3600.0),
        "defect": {
            "median": float(np.median(defect)),
            "p99": float(np.percentile(defect, 99)),
            "max": float(defect.max()),
        },
        "qp_iterations_median": float(np.median(data["qp_iterations"])),
        "lifted": lift is not None,
        "planned_this_run": planned,
        "planning_s_this_run": planned_s,
        "trajectories_per_s": planned / planned_s if planned_s > 0 else None,
    }
    (out / "dataset.json").write_text(json.dumps(meta, indent=1))
    return meta


def load_dataset(folder: Path, robot: str | None = None) -> tuple[dict, dict[str, np.ndarray]]:
    """(dataset.json, arrays) of a data set folder; with ``robot``, refuse one made for another robot."""
    meta_path, data_path = folder / "dataset.json", folder / "trajectories.npz"
    if not meta_path.is_file() or not data_path.is_file():
        raise GaitstackError(
            f"'{folder}' is not a trajectory data set (no dataset.json / trajectories.npz)",
            where=str(folder),
            fix="Make one with `gaitstack tvae dataset MANIFEST --out FOLDER`",
        )
    meta = json.loads(meta_path.read_text())
    if meta.get("format") != FORMAT:
        raise GaitstackError(
            f"data set format '{meta.get('format')}' is not '{FORMAT}'",
            where=str(meta_path),
            fix="Re-make the data set with this version of gaitstack-tvae",
        )
    if robot is not None and meta["robot"] != robot:
        raise GaitstackError(
            f"the data set in '{folder}' was made for robot '{meta['robot']}', not '{robot}'",
            where=str(meta_path),
            fix=f"Make one for '{robot}' (robot.name = \"{robot}\" in the data set's manifest)",
        )
    with np.load(data_path) as z:
        return meta, {k: z[k] for k in z.files}
