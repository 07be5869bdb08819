"""Task ``tvae-student``: the student distilled from a latent-action teacher by DAgger (phase 4 of the method).

Each iteration i: ``n_envs`` robots of the teacher's environment (the latent-action batch) run ``steps``
control steps; in each robot the teacher's action executes with probability beta_i = beta0 * beta_decay^i
(drawn per robot and iteration), the student's otherwise (DAgger's mixture; beta0 = 1 starts as behaviour
cloning). Every step records the student's inputs (proprioception without the privileged blocks, depth
every ``depth_every`` steps and held between, the terrain lidar: :mod:`gaitstack_tvae.onboard_rays`), the
teacher's action on its privileged observation (the label), where episodes start and the student's hidden
state. The data of the last ``buffer_iterations`` iterations (aggregated, bounded) train the student:
``epochs`` passes over sequences of ``chunk`` steps, BPTT from the hidden state the rollout had at each
chunk's start (as the student of that iteration computed it), the mean squared
error to the teacher's actions (clipped to [-1, 1]), Adam.

Figures per iteration (``history.json``): the on-policy action error (the fresh rollout's mean squared
error between student and teacher, before training on it), the share of the student-driven robots' episodes
that ended in a fall, the samples so far. Checkpoint after every iteration (student weights and Adam moments
as safetensors, iteration and history as JSON): a resumed run continues from the next iteration with the
current student; the aggregated data restart empty (they are tens of MB of depth images: not state to
commit). Result: ``student.onnx`` (one step: proprio, depth, lidar, h -> action, h) and ``student.json``.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from gaitstack import GaitstackError, Job, JobContext, Params
from gaitstack_primitives.env_params import LocomotionEnvParams
from pydantic import Field

from gaitstack_tvae.onboard_rays import DepthRaysParams, TerrainLidarParams

PRIVILEGED = ("base_height", "base_lin_vel", "height_scan")  # blocks of the teacher's observation a student lacks


class StudentParams(Params):
    teacher: str = Field(description="library folder of the latent-action teacher (`gaitstack tvae latent-ppo`)")
    env: LocomotionEnvParams = Field(
        default_factory=LocomotionEnvParams,
        description="the environment (the teacher's training environment; its robot is the manifest's)",
    )
    iterations: int = Field(30, ge=1, description="DAgger iterations")
    n_envs: int = Field(16, ge=1, description="robots per rollout")
    steps: int = Field(100, ge=2, description="control steps per robot per iteration")
    beta0: float = Field(1.0, ge=0, le=1, description="share of teacher-driven robots at the first iteration")
    beta_decay: float = Field(0.7, ge=0, le=1, description="beta_i = beta0 * beta_decay^i")
    buffer_iterations: int = Field(6, ge=1, description="iterations of data kept for training (aggregated)")
    epochs: int = Field(4, ge=1, description="passes over the buffer per iteration")
    chunk: int = Field(25, ge=2, description="BPTT sequence length [control steps]")
    minibatch: int = Field(16, ge=1, description="sequences per gradient step")
    learning_rate: float = Field(1e-3, gt=0, description="Adam step size")
    depth_every: int = Field(5, ge=1, description="depth refreshed every so many control steps (5: 10 Hz at 50 Hz)")
    depth: DepthRaysParams = Field(default_factory=DepthRaysParams, description="the depth camera (ray-cast)")
    lidar: TerrainLidarParams = Field(default_factory=TerrainLidarParams, description="the terrain lidar")
    hidden: int = Field(128, ge=8, description="GRU hidden size")
    seed: int = Field(0, ge=0, description="mixture, initialisation and minibatch seed")


def _torch():
    import torch

    torch.set_num_threads(1)
    return torch


def proprio_index(blocks: dict[str, int]) -> np.ndarray:
    """Columns of the teacher's observation the student sees: every block but the privileged ones."""
    cols, at = [], 0
    for name, size in blocks.items():
        if name not in PRIVILEGED:
            cols.extend(range(at, at + size))
        at += size
    return np.asarray(cols, dtype=np.int64)


class StudentInputs:
    """The student's inputs of a latent-action batch: proprioception, held depth, lidar (numpy)."""

    def __init__(self, batch, p: StudentParams) -> None:
        from gaitstack_tvae.onboard_rays import DepthRays, TerrainLidar

        self.batch, self.p = batch, p
        self.depth_rays = DepthRays(p.depth, batch.ix.base_body)
        self.lidar = TerrainLidar(p.lidar, batch.ix.base_body)
        self.columns = proprio_index(batch.obs_spec.blocks)
        B = batch.num_envs
        self.depth = np.ones((B, p.depth.rows * p.depth.cols), np.float32)
        self.age = np.zeros(B, dtype=np.int64)  # control steps since each robot's depth was taken

    def read(self, obs: np.ndarray, fresh: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(proprio (B, P), depth (B, rows * cols), lidar (B, L)) after a step; ``fresh`` (B,) bool: robots whose
        episode just started (their depth is taken now)."""
        b = self.batch
        due = fresh | (self.age % self.p.depth_every == 0)
        for i in np.flatnonzero(due):
            self.depth[i] = self.depth_rays.read(b.model, b.datas[i])
        self.age[due] = 0
        self.age += 1
        lidar = np.stack([self.lidar.read(b.model, d) for d in b.datas])
        return obs[:, self.columns].astype(np.float32), self.depth.copy(), lidar


class StudentDAgger(Job):
    def __init__(self, params: StudentParams) -> None:
        self.p = params

    def run_job(self, context: JobContext) -> dict[str, Any]:
        torch = _torch()
        from gaitstack import console
        from gaitstack_primitives.gait_library import find_primitive
        from gaitstack_primitives.policy_export import OnnxPolicy
        from rich.progress import Progress

        from gaitstack_tvae.latent_action import LatentActionParams
        from gaitstack_tvae.latent_action_batch import LatentActionBatch
        from gaitstack_tvae.student_policy import StudentNet
        from gaitstack_tvae.torch_checkpoint import load_torch_checkpoint, save_torch_checkpoint

        p, manifest, out = self.p, context.manifest, context.out_dir
        teacher = find_primitive(p.teacher, where="task.params.teacher")
        info = teacher.meta.get("latent")
        if info is None:
            raise GaitstackError(
                f"'{teacher.name}' is not a latent-action policy (no 'latent' in its primitive.json)",
                where="task.params.teacher",
                fix="Name a library entry written by `gaitstack tvae latent-ppo`",
            )
        robot = manifest.robot.spec.name
        if teacher.meta["robot"] != robot:
            raise GaitstackError(
                f"teacher '{teacher.name}' was trained for robot '{teacher.meta['robot']}', the manifest's robot is "
                f"'{robot}'",
                where="task.params.teacher",
                fix=f'Set robot.name = "{teacher.meta["robot"]}"',
            )
        latent = LatentActionParams.from_record(info, model=str(teacher.folder))
        env = p.env.model_copy(update={"robot": robot})
        batch = LatentActionBatch(env, latent, p.n_envs, p.seed)
        policy = OnnxPolicy(teacher.onnx_path)
        if policy.obs_size != batch.obs_spec.size:
            raise GaitstackError(
                f"teacher '{teacher.name}' takes {policy.obs_size} observations, this environment gives "
                f"{batch.obs_spec.size}",
                where="task.params.env",
                fix="Use the teacher's training environment (its train.toml's task.params.env)",
            )
        inputs = StudentInputs(batch, p)
        torch.manual_seed(p.seed)
        net = StudentNet(len(inputs.columns), p.lidar.bins, p.depth.rows, p.depth.cols, batch.action_dim, p.hidden)
        optimiser = torch.optim.Adam(net.parameters(), lr=p.learning_rate)
        ckpt = out / "checkpoint"
        history: list[dict[str, Any]] = []
        first, trained_s = 0, 0.0
        if context.resume and (ckpt / "state.json").is_file():
            state = json.loads((ckpt / "state.json").read_text())
            load_torch_checkpoint(ckpt, "student", net, optimiser)
            first, history, trained_s = state["iteration"], state["history"], state["trained_s"]
        total = context.budget or p.iterations
        rng = np.random.default_rng([p.seed, first])
        obs = batch.reset()
        proprio, depth, lidar = inputs.read(obs, np.ones(p.n_envs, bool))
        h = net.initial_state(p.n_envs)
        buffer: list[dict[str, np.ndarray]] = []
        start_time = time.perf_counter()
        with Progress(console=console, transient=True, disable=not context.progress) as bar:
            task = bar.add_task("DAgger", total=total, completed=first)
            for it in range(first, total):
                beta = p.beta0 * p.beta_decay**it
                use_teacher = rng.random(p.n_envs) < beta
                rollout = {k: [] for k in ("proprio", "depth", "lidar", "label", "starts", "h_in")}
                starts = np.ones(p.n_envs, bool) if it == first else np.zeros(p.n_envs, bool)
                falls = episodes = 0
                squared = []
                for _ in range(p.steps):
                    label = np.clip(policy(obs), -1.0, 1.0)
                    rollout["h_in"].append(h[0].numpy().copy())  # before this step's episode-start reset
                    with torch.no_grad():
                        h = h * torch.as_tensor(~starts, dtype=h.dtype)[None, :, None]
                        a, h = net(
                            torch.as_tensor(proprio)[:, None],
                            torch.as_tensor(depth).reshape(p.n_envs, 1, p.depth.rows, p.depth.cols),
                            torch.as_tensor(lidar)[:, None],
                            h,
                        )
                    student = np.clip(a[:, 0].numpy(), -1.0, 1.0)
                    for key, value in (("proprio", proprio), ("depth", depth), ("lidar", lidar), ("label", label)):
                        rollout[key].append(value)
                    rollout["starts"].append(starts.copy())
                    squared.append(np.mean((student - label) ** 2, axis=1))
                    action = np.where(use_teacher[:, None], label, student)
                    obs, _, term, trunc, _ = batch.step(action)
                    done = term | trunc
                    falls += int((term & ~use_teacher).sum())
                    episodes += int((done & ~use_teacher).sum())
                    if done.any():
                        obs = batch.reset(done)
                    starts = done
                    proprio, depth, lidar = inputs.read(obs, done)
                data = {k: np.stack(v, axis=1) for k, v in rollout.items()}  # (B, T, ...)
                if it == 0 and first == 0:  # fix the input normalisation on the first rollout
                    flat_p = data["proprio"].reshape(-1, data["proprio"].shape[-1])
                    flat_l = data["lidar"].reshape(-1, data["lidar"].shape[-1])
                    net.p_mean.copy_(torch.as_tensor(flat_p.mean(0)))
                    net.p_std.copy_(torch.as_tensor(flat_p.std(0) + 1e-3))
                    net.l_mean.copy_(torch.as_tensor(flat_l.mean(0)))
                    net.l_std.copy_(torch.as_tensor(flat_l.std(0) + 1e-2))
                buffer = [*buffer, data][-p.buffer_iterations :]
                loss = self._train(net, optimiser, buffer, rng, torch)
                trained_s += time.perf_counter() - start_time
                start_time = time.perf_counter()
                row = {
                    "iteration": it,
                    "beta": beta,
                    "samples": (it + 1) * p.n_envs * p.steps,
                    "on_policy_action_mse": float(np.mean(squared)),
                    "student_episodes": episodes,
                    "student_falls": falls,
                    "train_loss": loss,
                    "trained_s": trained_s,
                }
                history.append(row)
                bar.update(task, completed=it + 1, description=f"DAgger: action mse {row['on_policy_action_mse']:.4f}")
                save_torch_checkpoint(ckpt, "student", net, optimiser)
                state = {"iteration": it + 1, "history": history, "trained_s": trained_s}
                (ckpt / "state.json").write_text(json.dumps(state, indent=1) + "\n")
        (out / "history.json").write_text(json.dumps(history, indent=1) + "\n")
        onnx_gap = self._export(out, net, inputs, teacher, batch, torch)
        return {
            "iterations": total,
            "samples": total * p.n_envs * p.steps,
            "first_on_policy_action_mse": history[0]["on_policy_action_mse"] if history else None,
            "last_on_policy_action_mse": history[-1]["on_policy_action_mse"] if history else None,
            "onnx_vs_torch": onnx_gap,
            "trained_s": trained_s,
            "success": bool(history),
        }

    def _train(self, net, optimiser, buffer, rng, torch) -> float:
        p = self.p
        sequences = []  # (data index, robot, first step)
        for d, data in enumerate(buffer):
            B, T = data["label"].shape[:2]
            for b in range(B):
                for t0 in range(0, T - p.chunk + 1, p.chunk):
                    sequences.append((d, b, t0))
        losses = []
        for _ in range(p.epochs):
            order = rng.permutation(len(sequences))
            for a in range(0, len(order), p.minibatch):
                picked = [sequences[k] for k in order[a : a + p.minibatch]]

                def gather(key, picked=picked):
                    return torch.as_tensor(np.stack([buffer[d][key][b, t0 : t0 + p.chunk] for d, b, t0 in picked]))

                # BPTT from the hidden state the rollout had at the chunk's first step (zeroed there by
                # ``starts`` where an episode began)
                h = torch.as_tensor(np.stack([buffer[d]["h_in"][b, t0] for d, b, t0 in picked]))[None]
                starts = gather("starts")
                depth = gather("depth").reshape(len(picked), p.chunk, p.depth.rows, p.depth.cols)
                out, _ = net(gather("proprio"), depth, gather("lidar"), h, starts)
                loss = torch.mean((out - gather("label")) ** 2)
                optimiser.zero_grad(set_to_none=True)
                loss.backward()
                torch.nn.utils.clip_grad_norm_(net.parameters(), 1.0)
                optimiser.step()
                losses.append(float(loss))
        return float(np.mean(losses)) if losses else float("nan")

    def _export(self, out: Path, net, inputs: StudentInputs, teacher, batch, torch) -> float:
        import onnxruntime as ort

        from gaitstack_tvae.student_policy import StudentStep

        p = self.p
        net.eval()
        step = StudentStep(net)
        B = 2
        example = (
            torch.zeros(B, len(inputs.columns)),
            torch.ones(B, p.depth.rows, p.depth.cols),
            torch.zeros(B, p.lidar.bins),
            torch.zeros(1, B, p.hidden),
        )
        torch.onnx.export(
            step,
            example,
            str(out / "student.onnx"),
            input_names=["proprio", "depth", "lidar", "h"],
            output_names=["action", "h_next"],
            dynamic_axes={"proprio": {0: "b"}, "depth": {0: "b"}, "lidar": {0: "b"}, "h": {1: "b"}},
            dynamo=False,
        )
        g = torch.Generator().manual_seed(1)
        probe = (
            torch.randn(B, len(inputs.columns), generator=g),
            torch.rand(B, p.depth.rows, p.depth.cols, generator=g),
            torch.randn(B, p.lidar.bins, generator=g) * 0.05,
            torch.randn(1, B, p.hidden, generator=g) * 0.1,
        )
        with torch.no_grad():
            want = step(*probe)[0].numpy()
        session = ort.InferenceSession(str(out / "student.onnx"), providers=["CPUExecutionProvider"])
        got = session.run(None, dict(zip(["proprio", "depth", "lidar", "h"], [t.numpy() for t in probe])))[0]
        gap = float(np.max(np.abs(got - want)))
        record = {
            "robot": batch.robot.name,
            "teacher": str(teacher.folder),
            "latent": teacher.meta["latent"],
            "control_dt": batch.control_dt,
            "proprio_columns": inputs.columns.tolist(),
            "teacher_blocks": batch.obs_spec.blocks,
            "depth": p.depth.model_dump(mode="json"),
            "lidar": p.lidar.model_dump(mode="json"),
            "depth_every": p.depth_every,
            "hidden": p.hidden,
            "onnx_vs_torch": gap,
        }
        (out / "student.json").write_text(json.dumps(record, indent=1) + "\n")
        # the folder is a library entry the latent-policy controller plays: the teacher's primitive.json (its
        # action, observation layout, periods) with the student's record, the decoders and their record
        from gaitstack_tvae.latent_action import copy_tvae_files

        copy_tvae_files(teacher.folder, out, teacher.meta["latent"]["gaits"])
        meta = dict(teacher.meta) | {
            "name": out.name,
            "gait": f"student-{teacher.meta['latent']['gait_mode']}",
            "student": record,
            "training": {"teacher": teacher.name, "dagger": p.model_dump(mode="json", exclude={"env"})},
        }
        (out / "primitive.json").write_text(json.dumps(meta, indent=1) + "\n")
        return gap
