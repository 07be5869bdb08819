"""Task ``tvae-train``: the TVAE trained on a lifted trajectory data set (``gaitstack tvae train MANIFEST``).

AdamW on minibatches drawn with replacement from the training windows (``tvae_windows``), one torch
thread, a cosine learning rate over ``total_samples``; every ``eval_every`` samples the validation
figures (normalised MSE of the torques decoded from mu, KL, the *active* latent dimensions: those whose
mu varies over the validation windows by more than 0.01, Burda et al. 2016) go into ``history.json``
and the resumable state into ``<out>/checkpoint`` (weights and optimiser moments as safetensors, step
and figures as JSON; every batch is drawn from (seed, step), so a resumed run is the same run). At the
end: ``encoder.onnx`` (raw window (B, 3, 23) -> mu (B, 16)), ``decoder_<gait>.onnx`` (z (B, 16) ->
torques (B, 12) [N m]), both with the normaliser inside the graph, checked against torch, and
``tvae.json`` with the figures and how the model was made.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from gaitstack import GaitstackError, Job, JobContext, Params
from pydantic import Field

from gaitstack_tvae.trajectory_dataset import GAIT_IDS, load_dataset
from gaitstack_tvae.tvae_windows import FRAMES, Normaliser, fit_normaliser, split, windows_of


class TVAETrainParams(Params):
    dataset: str = Field(
        description="folder of a lifted data set (`gaitstack tvae dataset`), relative to the working directory"
    )
    gaits: list[str] = Field(
        default_factory=lambda: ["trot", "bound"], description="one decoder per gait, in this order"
    )
    total_samples: int = Field(6_000_000, ge=1, description="training samples (windows drawn, with replacement)")
    batch: int = Field(256, ge=1, description="minibatch size")
    learning_rate: float = Field(1e-3, gt=0.0, description="AdamW's peak learning rate (cosine to 5 % of it)")
    weight_decay: float = Field(1e-4, ge=0.0, description="AdamW's weight decay")
    beta: float = Field(0.1, ge=0.0, description="KL weight (the paper's 0.1)")
    target: str = Field(
        "tau_policy",
        description="what the decoders learn: tau_policy (the torques under the policy's torque law, PD toward the "
        "default pose) or tau (the planned joint torques)",
    )
    joint_sum: bool = Field(
        True, description="reconstruction summed over the joints (False: averaged, a 12x heavier KL)"
    )
    validation_share: float = Field(0.1, gt=0.0, lt=0.5, description="share of trajectories held out")
    eval_every: int = Field(500_000, ge=1, description="samples between validations and checkpoints")
    d_model: int = Field(69, ge=3, description="embedding width of a frame (a multiple of nhead)")
    nhead: int = Field(3, ge=1, description="attention heads")
    layers: int = Field(4, ge=1, description="pre-norm encoder layers")
    feedforward: int = Field(256, ge=8, description="feed-forward width of an encoder layer")
    latent: int = Field(16, ge=1, description="latent dimensions")
    decoder_hidden: int = Field(256, ge=8, description="width of the decoders' two hidden layers")
    seed: int = Field(0, ge=0, description="initialisation, split and minibatch seed")
    pause_at: int | None = Field(
        None,
        ge=1,
        description="stop once this many samples are trained, keeping the checkpoint (a time-boxed session); "
        "the same command without it resumes the same run",
    )
    export: bool = Field(True, description="export the ONNX models and tvae.json at the end")


def _torch():
    import torch

    # one thread: the machine's other core trains beside it (bench_tvae.py: two threads 1.13x one on an idle
    # machine; the prototype measured them 6-8x slower, shared/notes/tvae.md)
    torch.set_num_threads(1)
    return torch


def _gait_ids(p: TVAETrainParams, data: dict[str, np.ndarray], where: str) -> list[int]:
    present = sorted({g for g, i in GAIT_IDS.items() if (data["gait"] == i).any()})
    ids = []
    for gait in p.gaits:
        if gait not in GAIT_IDS:
            raise GaitstackError(f"unknown gait '{gait}'", where="task.params.gaits", choices=GAIT_IDS, got=gait)
        if gait not in present:
            raise GaitstackError(
                f"a decoder for gait '{gait}' was asked for, but the data set in '{where}' has no '{gait}' "
                f"trajectories (it has {present})",
                where="task.params.gaits",
                fix=f"Train decoders for {present}, or make a data set with {gait} trajectories",
            )
        ids.append(GAIT_IDS[gait])
    return ids


class TVAETraining(Job):
    def __init__(self, params: TVAETrainParams) -> None:
        self.p = params

    def run_job(self, context: JobContext) -> dict[str, Any]:
        p, out = self.p, context.out_dir
        torch = _torch()
        from gaitstack import console
        from rich.progress import Progress

        from gaitstack_tvae.torch_checkpoint import load_torch_checkpoint, save_torch_checkpoint
        from gaitstack_tvae.tvae_model import TVAE, tvae_loss

        folder = Path(p.dataset)
        robot = context.manifest.robot.spec.name
        meta, data = load_dataset(folder, robot=robot)
        if not meta.get("lifted"):
            raise GaitstackError(
                f"the data set in '{folder}' is not lifted onto the robot (no joint torques)",
                where="task.params.dataset",
                fix="Make it with `gaitstack tvae dataset` (the job lifts every trajectory)",
            )
        ids = _gait_ids(p, data, str(folder))
        decoder_of = {gid: k for k, gid in enumerate(ids)}
        keep = np.flatnonzero(np.isin(data["gait"], ids))
        train_t, val_t = split(len(keep), p.validation_share, p.seed)
        if p.target not in ("tau_policy", "tau") or p.target not in data:
            raise GaitstackError(
                f"the data set in '{folder}' has no '{p.target}' torques",
                where="task.params.target",
                choices=[k for k in ("tau_policy", "tau") if k in data],
                got=p.target,
                fix="Re-make the data set with this version of `gaitstack tvae dataset`",
            )
        train, val = windows_of(data, keep[train_t], p.target), windows_of(data, keep[val_t], p.target)
        norm = fit_normaliser(train, tuple(p.gaits))
        x_train, y_train = torch.from_numpy(norm.inputs(train.windows)), torch.from_numpy(norm.torques(train.torques))
        g_train = torch.from_numpy(np.array([decoder_of[g] for g in train.gait]))
        x_val, y_val = torch.from_numpy(norm.inputs(val.windows)), torch.from_numpy(norm.torques(val.torques))
        g_val = torch.from_numpy(np.array([decoder_of[g] for g in val.gait]))
        torch.manual_seed(p.seed)
        model = TVAE(
            frame_dim=train.windows.shape[-1],
            frames=FRAMES,
            d_model=p.d_model,
            nhead=p.nhead,
            layers=p.layers,
            feedforward=p.feedforward,
            latent=p.latent,
            n_joints=train.torques.shape[-1],
            n_gaits=len(ids),
            decoder_hidden=p.decoder_hidden,
        )
        optimiser = torch.optim.AdamW(model.parameters(), lr=p.learning_rate, weight_decay=p.weight_decay)
        steps = -(-(context.budget or p.total_samples) // p.batch)
        ckpt = out / "checkpoint"
        step, history, trained_s = 0, [], 0.0
        identity = p.model_dump(mode="json", exclude={"pause_at", "export"})
        fingerprint = {"params": identity, "dataset": meta["params"], "steps": steps}
        if context.resume and (ckpt / "state.json").is_file():
            state = json.loads((ckpt / "state.json").read_text())
            if state["fingerprint"] != fingerprint:
                raise GaitstackError(
                    f"'{ckpt}' holds a training with other parameters or another data set",
                    where=str(out),
                    fix="Use another --out folder, or --fresh to start over",
                )
            load_torch_checkpoint(ckpt, "model", model, optimiser)
            step, history, trained_s = state["step"], state["history"], state["trained_s"]

        def lr_at(k: int) -> float:
            return p.learning_rate * (0.05 + 0.95 * 0.5 * (1.0 + np.cos(np.pi * min(k / steps, 1.0))))

        def evaluate() -> dict[str, float]:
            model.eval()
            with torch.no_grad():
                mus, errors, kls = [], [], []
                for a in range(0, len(x_val), 4096):
                    tau_hat, mu, logvar = model(x_val[a : a + 4096], g_val[a : a + 4096], sample=False)
                    _, rec, kl = tvae_loss(tau_hat, y_val[a : a + 4096], mu, logvar, p.beta)
                    mus.append(mu)
                    errors.append(float(rec) * len(mu))
                    kls.append(float(kl) * len(mu))
                mu = torch.cat(mus)
            model.train()
            return {
                "samples": step * p.batch,
                "validation_nmse": sum(errors) / len(x_val),
                "validation_kl": sum(kls) / len(x_val),
                "active_dims": int((mu.var(dim=0) > 0.01).sum()),
                "trained_s": trained_s,
            }

        def checkpoint() -> None:
            save_torch_checkpoint(ckpt, "model", model, optimiser)
            state = {"fingerprint": fingerprint, "step": step, "history": history, "trained_s": trained_s}
            (ckpt / "state.json").write_text(json.dumps(state, indent=1))

        every = max(1, p.eval_every // p.batch)
        n_train = len(x_train)
        model.train()
        with Progress(console=console, transient=True, disable=not context.progress) as bar:
            task = bar.add_task(f"training the TVAE ({n_train} windows)", total=steps, completed=step)
            stop = steps if p.pause_at is None else min(steps, -(-p.pause_at // p.batch))
            while step < stop:
                start = time.perf_counter()
                for _ in range(min(every - step % every, stop - step)):
                    index = torch.from_numpy(np.random.default_rng([p.seed, step]).integers(n_train, size=p.batch))
                    torch.manual_seed(p.seed * 1_000_003 + step)
                    for group in optimiser.param_groups:
                        group["lr"] = lr_at(step)
                    tau_hat, mu, logvar = model(x_train[index], g_train[index])
                    loss, _, _ = tvae_loss(tau_hat, y_train[index], mu, logvar, p.beta, p.joint_sum)
                    optimiser.zero_grad(set_to_none=True)
                    loss.backward()
                    optimiser.step()
                    step += 1
                trained_s += time.perf_counter() - start
                history.append(evaluate())
                checkpoint()
                bar.update(task, completed=step, description=f"validation NMSE {history[-1]['validation_nmse']:.4f}")
        final = history[-1] if history else evaluate()
        metrics: dict[str, Any] = {
            "name": context.manifest.name,
            "out_dir": str(out),
            "validation_nmse": final["validation_nmse"],
            "active_dims": final["active_dims"],
            "samples": step * p.batch,
            "trained_s": trained_s,
        }
        if step < steps or not p.export:
            return metrics | {"paused": step < steps}
        norm.save(out / "normaliser")
        onnx_error = export_models(model, norm, out, val.windows[:64])
        record = {
            "robot": robot,
            "dataset": str(folder),
            "dataset_format": meta["format"],
            "frame_dt": float(meta["params"]["dt"]),
            "target": p.target,
            "law": {k: meta["params"][f"law_{k}"] for k in ("kp", "kd", "pose")} if p.target == "tau_policy" else None,
            "gaits": p.gaits,
            "params": p.model_dump(mode="json"),
            "parameters": sum(t.numel() for t in model.parameters()),
            "train_windows": n_train,
            "validation_windows": len(x_val),
            "masked_inputs": [int(i) for i in np.flatnonzero(norm.mask == 0)],
            "samples": step * p.batch,
            "trained_s": trained_s,
            "samples_per_s": step * p.batch / trained_s if trained_s > 0 else None,
            "onnx_vs_torch": onnx_error,
            **{k: final[k] for k in ("validation_nmse", "validation_kl", "active_dims")},
        }
        (out / "tvae.json").write_text(json.dumps(record, indent=1))
        (out / "history.json").write_text(json.dumps(history, indent=1))
        return metrics | {"samples_per_s": record["samples_per_s"] or 0.0, "onnx_vs_torch": onnx_error}


def export_models(model, norm: Normaliser, out: Path, windows: np.ndarray) -> float:
    """encoder.onnx and decoder_<gait>.onnx with the normaliser inside; returns the largest |ONNX - torch|
    of mu and of the decoded torques [N m] on raw check windows (k, 3, 23)."""
    import onnxruntime as ort
    import torch

    class Encoder(torch.nn.Module):
        def __init__(self) -> None:
            super().__init__()
            self.model = model
            self.register_buffer("mean", torch.as_tensor(norm.input_mean, dtype=torch.float32))
            self.register_buffer("scale", torch.as_tensor(norm.mask / norm.input_std, dtype=torch.float32))

        def forward(self, window):
            return self.model.encode((window - self.mean) * self.scale)[0]

    class Decoder(torch.nn.Module):
        def __init__(self, k: int) -> None:
            super().__init__()
            self.decoder = model.decoders[k]
            self.register_buffer("mean", torch.as_tensor(norm.torque_mean, dtype=torch.float32))
            self.register_buffer("std", torch.as_tensor(norm.torque_std, dtype=torch.float32))

        def forward(self, z):
            return self.decoder(z) * self.std + self.mean

    model.eval()
    batch = torch.export.Dim("batch")
    raw = torch.as_tensor(windows, dtype=torch.float32)
    with torch.no_grad():
        torch.onnx.export(
            Encoder().eval(),
            (raw,),
            str(out / "encoder.onnx"),
            input_names=["window"],
            output_names=["mu"],
            dynamic_shapes=({0: batch},),
            opset_version=18,
            dynamo=True,
            external_data=False,
            verbose=False,
        )
        for k, gait in enumerate(norm.gaits):
            torch.onnx.export(
                Decoder(k).eval(),
                (torch.zeros((2, model.latent)),),
                str(out / f"decoder_{gait}.onnx"),
                input_names=["z"],
                output_names=["torque"],
                dynamic_shapes=({0: batch},),
                opset_version=18,
                dynamo=True,
                external_data=False,
                verbose=False,
            )
        mu_torch = model.encode(torch.as_tensor(norm.inputs(windows)))[0]
    options = ort.SessionOptions()
    options.intra_op_num_threads = 1
    encoder = ort.InferenceSession(str(out / "encoder.onnx"), options, providers=["CPUExecutionProvider"])
    mu_onnx = encoder.run(None, {"window": raw.numpy()})[0]
    worst = float(np.abs(mu_onnx - mu_torch.numpy()).max())
    for k, gait in enumerate(norm.gaits):
        decoder = ort.InferenceSession(str(out / f"decoder_{gait}.onnx"), options, providers=["CPUExecutionProvider"])
        with torch.no_grad():
            want = (
                model.decoders[k](mu_torch) * torch.as_tensor(norm.torque_std) + torch.as_tensor(norm.torque_mean)
            ).numpy()
        got = decoder.run(None, {"z": mu_torch.numpy().astype(np.float32)})[0]
        worst = max(worst, float(np.abs(got - want).max()))
    model.train()
    return worst
