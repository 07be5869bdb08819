"""``train-primitive``: train a gait primitive with PPO (stable-baselines3) and put it in the library.

The manifest names the robot, the controller ``primitive`` (its ``name`` is the library entry this
job writes) and this task. Training: SB3's PPO (a maintained implementation; nothing here
re-implements PPO) on :class:`~.sb3_vec_env.LocomotionVecEnv` with SB3's ``VecNormalize``; actor and
critic MLPs ``net_arch`` (default 256-128-32) with LeakyReLU; seeded; TensorBoard logs in
``<out>/tb`` (SB3's rollout/train scalars plus ``reward/<term>`` per reward term and ``episode/fell``).

Checkpoints, atomically and without pickle (:mod:`.training_state`), every ``checkpoint_every``
samples, after the PPO update that crossed the mark: into ``<out>/checkpoint/``, or into
``state_dir`` when the manifest names one (a small folder meant to be committed, so that a training
that outlives one machine continues on another from a fresh clone). Running the same command again
resumes from it.

Result: ``<library>/<name>/`` (see :mod:`.gait_library`), ``learning_curve.csv`` / ``.png``.
"""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path
from typing import Any, Literal

import numpy as np
from gaitstack import GaitstackError, Job, JobContext, Params
from pydantic import Field, model_validator

from gaitstack_primitives.env_params import LocomotionEnvParams
from gaitstack_primitives.learning_curve_csv import write_learning_curve
from gaitstack_primitives.policy_evaluation import BestPolicy, EvaluationParams, evaluate_policy, score
from gaitstack_primitives.reference_curriculum import ReferenceCurriculum
from gaitstack_primitives.training_state import find_training_state, load_training_state, save_training_state


def _init_state(value: str) -> Path:
    """The training-state folder a fine-tune starts from: ``value`` itself, or its ``checkpoint/`` or
    ``state/`` (a run folder, or a committed ``results/.../state``)."""
    path = Path(value)
    for candidate in (path, path / "checkpoint", path / "state"):
        found = find_training_state(candidate)
        if found is not None:
            return found
    pickled = (
        sorted(p.name for p in path.glob("*") if p.suffix in (".pkl", ".zip", ".pt", ".pth")) if path.is_dir() else []
    )
    if pickled:
        raise GaitstackError(
            f"'{value}' holds {', '.join(pickled)}: pickle-based files, which gaitstack never loads (unpickling "
            "runs whatever code the file carries)",
            where="task.params.init_from",
            fix="Convert a trusted stable-baselines3 checkpoint once with tools/primitives/convert_sb3_checkpoint.py, "
            "or start from a training state (tensors.safetensors, normalizer.npz, state.json)",
        )
    raise GaitstackError(
        f"no training state in '{value}'",
        where="task.params.init_from",
        fix="Name a folder holding tensors.safetensors, normalizer.npz and state.json (a "
        "training's <out>/checkpoint, its state_dir, or a results/primitives/*/state folder); "
        "a library primitive holds only its ONNX policy and cannot be fine-tuned",
    )


def build_ppo(ppo: PPOParams, vecnorm, seed: int, tensorboard: Path | None = None):
    """SB3's PPO with this job's settings (the same call for new runs, resumes and tools)."""
    from stable_baselines3 import PPO

    from gaitstack_primitives.bounded_mean_policy import BoundedMeanPolicy
    from gaitstack_primitives.torch_setup import import_torch

    torch = import_torch()
    arch = list(ppo.net_arch)
    return PPO(
        BoundedMeanPolicy,  # SB3's MlpPolicy, plus the bounds loss when ppo.mean_bound_coef > 0
        vecnorm,
        n_steps=ppo.n_steps,
        batch_size=ppo.batch_size,
        n_epochs=ppo.n_epochs,
        learning_rate=ppo.learning_rate,
        gamma=ppo.gamma,
        gae_lambda=ppo.gae_lambda,
        clip_range=ppo.clip_range,
        ent_coef=ppo.ent_coef,
        vf_coef=ppo.vf_coef,
        max_grad_norm=ppo.max_grad_norm,
        target_kl=ppo.target_kl,
        seed=seed,
        device="cpu",
        verbose=0,
        tensorboard_log=str(tensorboard) if tensorboard else None,
        policy_kwargs={
            "net_arch": {"pi": arch, "vf": arch},
            "log_std_init": ppo.log_std_init,
            "activation_fn": getattr(torch.nn, ACTIVATIONS[ppo.activation]),
            "mean_bound_coef": ppo.mean_bound_coef,
            "mean_soft_bound": ppo.mean_soft_bound,
            "ent_coef": ppo.ent_coef,
        },
    )


def model_from_state(folder: Path | str, n_envs: int | None = None, best: bool = False):
    """(model, vecnorm, venv) rebuilt from a training-state folder alone (its state.json records the
    environment and the PPO settings): tools read a trained policy's torch weights this way. ``best``: the
    best evaluated policy the state kept (with its observation statistics; what the library got) instead of
    the last weights."""
    from stable_baselines3.common.vec_env import VecNormalize

    from gaitstack_primitives.sb3_vec_env import LocomotionVecEnv

    found = find_training_state(Path(folder))
    if found is None:
        raise GaitstackError(f"no training state in '{folder}'", where=str(folder))
    meta = json.loads((found / "state.json").read_text())
    if "env" not in meta or "ppo" not in meta:
        raise GaitstackError(f"'{found}' does not record its environment and PPO settings", where=str(found))
    ppo = PPOParams.model_validate(meta["ppo"])
    venv = LocomotionVecEnv(LocomotionEnvParams.model_validate(meta["env"]), n_envs or ppo.n_envs, 0)
    vecnorm = VecNormalize(
        venv, norm_obs=ppo.normalize_obs, norm_reward=ppo.normalize_reward, clip_obs=ppo.clip_obs, gamma=ppo.gamma
    )
    model = build_ppo(ppo, vecnorm, 0)
    kept = BestPolicy()
    load_training_state(found, model, vecnorm, venv.batch.rng, restore_environments=False, best=kept)
    if best:
        if kept.record is None:
            raise GaitstackError(f"'{found}' keeps no best evaluated policy", where=str(found))
        kept.apply(model, vecnorm)
    vecnorm.training = False
    return model, vecnorm, venv


def _start_from_best(kept: BestPolicy, model, folder: Path) -> None:
    """Put the best evaluated policy ``kept`` (loaded from ``folder``) into ``model`` with a fresh
    optimiser: the state's Adam moments belong to its last weights, not to these."""
    if kept.record is None:
        raise GaitstackError(
            f"'{folder}' keeps no best evaluated policy (its training ran without evaluation)",
            where="task.params.init_policy",
            choices=["last", "best"],
            fix='Use init_policy = "last", or a state trained with task.params.evaluation set',
        )
    # BestPolicy.apply also loads the observation statistics that scored it
    kept.apply(model, model.get_env())
    model.policy.optimizer = model.policy.optimizer_class(
        model.policy.parameters(), lr=model.lr_schedule(1.0), **model.policy.optimizer_kwargs
    )


def _revive_constant_inputs(vecnorm, floor: float = 1e-6) -> None:
    """Give observation dimensions that never varied in the checkpoint's run (running variance
    below ``floor``) unit variance. A fine-tune that starts using such an input (e.g. the yaw-rate
    slot under heading hold) would otherwise see it scaled by 1/sqrt(epsilon) = 1e4 and clipped to
    +-clip_obs, a jolt that can wreck the policy; a still-constant input normalises to 0 either way."""
    var = vecnorm.obs_rms.var
    var[var < floor] = 1.0


class PPOParams(Params):
    n_envs: int = Field(32, ge=1, description="environments stepped together (one batch)")
    n_steps: int = Field(64, ge=1, description="steps per environment per rollout")
    batch_size: int = Field(512, ge=1, description="minibatch size")
    n_epochs: int = Field(5, ge=1, description="epochs per rollout")
    learning_rate: float = Field(3e-4, gt=0, description="Adam step size")
    gamma: float = Field(0.99, gt=0, le=1, description="discount")
    gae_lambda: float = Field(0.95, ge=0, le=1, description="GAE lambda")
    clip_range: float = Field(0.2, gt=0, description="PPO ratio clip")
    ent_coef: float = Field(0.0, ge=0, description="entropy bonus")
    vf_coef: float = Field(0.5, ge=0, description="value loss weight")
    max_grad_norm: float = Field(1.0, gt=0, description="gradient clip")
    target_kl: float | None = Field(None, gt=0, description="early stop of the epochs at this KL")
    net_arch: list[int] = Field([256, 128, 32], min_length=1, description="hidden sizes of actor and critic")
    activation: Literal["leaky_relu", "elu", "tanh", "relu"] = Field("leaky_relu", description="hidden activation")
    log_std_init: float = Field(-1.0, description="initial log std of the Gaussian policy")
    max_action_std: float | None = Field(
        None,
        gt=0,
        description="upper bound of the policy's action std, log_std clamped before every rollout; "
        "SB3 scores the unclipped Gaussian while the environment clips actions to [-1, 1], so nothing else "
        "stops the std from growing past the action range (long fine-tunes reached std 4-10: bang-bang "
        "exploration the deterministic policy never sees); unset: unbounded",
    )
    mean_bound_coef: float = Field(
        0.0,
        ge=0,
        description="weight c of the bounds loss on the Gaussian's mean, c * sum_j relu(|mu_j| - "
        "mean_soft_bound)^2 per sample (bounded_mean_policy.py: the environment clips actions to [-1, 1], so "
        "nothing else pulls a mean past the bound back; needs ent_coef > 0); 0: off",
    )
    mean_soft_bound: float = Field(
        1.1, gt=0, description="|mu| past which the bounds loss acts (a little past the action clip of 1)"
    )
    normalize_obs: bool = Field(True, description="VecNormalize observations")
    normalize_reward: bool = Field(True, description="VecNormalize rewards (by the return's std)")
    clip_obs: float = Field(10.0, gt=0, description="clip of normalised observations")
    torch_threads: int = Field(1, ge=1, description="torch intra-op threads (1 for small networks)")

    @model_validator(mode="after")
    def _bounds_loss_needs_entropy(self) -> PPOParams:
        if self.mean_bound_coef > 0 and self.ent_coef <= 0:
            raise ValueError(
                f"ppo.mean_bound_coef = {self.mean_bound_coef} needs ppo.ent_coef > 0 (the bounds loss enters "
                "SB3's loss through the entropy term); set ent_coef to e.g. 0.001, or mean_bound_coef = 0"
            )
        return self


class TrainPrimitiveParams(Params):
    env: LocomotionEnvParams = Field(
        default_factory=LocomotionEnvParams, description="the environment (its robot is the manifest's)"
    )
    ppo: PPOParams = Field(default_factory=PPOParams, description="PPO settings")
    total_timesteps: int = Field(20_000_000, ge=1, description="samples of the full run")
    checkpoint_every: int = Field(200_000, ge=1, description="samples between checkpoints")
    gait: str = Field("", description="label of the gait (defaults to the reward machine's name)")
    transition_pose: str | None = Field(
        None,
        description="robot.toml pose a gait scheduler passes through when it switches into or out of this "
        "primitive ('stand' for walk and run, 'crouch' for slope, stairs and crouch); recorded in primitive.json",
    )
    gamma_reference: dict[str, float] | None = Field(
        None,
        description="the discount of the method this training reproduces, as {gamma, control_hz} (e.g. "
        "{gamma = 0.994, control_hz = 1000}); primitive.json records it beside this run's gamma and the gamma of "
        "the same time horizon at this run's control rate, gamma_ref ** (f_ref / f)",
    )
    library: str | None = Field(
        None, description="gait-library folder to write the primitive into (default <out>/library)"
    )
    state_dir: str | None = Field(
        None,
        description="folder of the resumable training state (pickle-free, a few "
        "MB; relative to the working directory), instead of <out>/checkpoint: commit it "
        "and `gaitstack train` continues the run on any machine",
    )
    evaluation: EvaluationParams | None = Field(
        None,
        description="evaluate the policy every so many samples on held-out episodes and export the best "
        "(policy_evaluation.py); unset: no evaluations, the last policy is exported",
    )
    init_from: str | None = Field(
        None,
        description="fine-tune: start from this training state (a folder of "
        "tensors.safetensors, normalizer.npz, state.json, or a run folder holding one in "
        "checkpoint/ or state/: weights, optimiser, normaliser, learning curve) when the "
        "run has no state of its own; the budget counts its samples too",
    )
    init_policy: Literal["last", "best"] = Field(
        "last",
        description="which policy of init_from's state a fine-tune starts from: 'last' (the state's own "
        "weights and optimiser) or 'best' (the best evaluated policy the state kept, with its observation "
        "statistics and a fresh optimiser; needs a state trained with evaluation)",
    )

    @model_validator(mode="after")
    def _a_gate_needs_evaluations(self) -> TrainPrimitiveParams:
        if self.env.imitation.blend_gate is not None and self.evaluation is None:
            raise ValueError(
                "env.imitation.blend_gate advances the reference curriculum on held-out evaluations; there are "
                "none: add evaluation = { every = ..., episodes = ... }, or drop blend_gate"
            )
        return self


ACTIVATIONS = {"leaky_relu": "LeakyReLU", "elu": "ELU", "tanh": "Tanh", "relu": "ReLU"}


class TrainPrimitive(Job):
    controller_name = "primitive"  # the controller that plays what this job writes

    def __init__(self, params: TrainPrimitiveParams) -> None:
        self.p = params

    def make_vec_env(self, env_params: LocomotionEnvParams, num_envs: int, seed: int):
        """The training (and evaluation) environments; a subclass returns one over another batch."""
        from gaitstack_primitives.sb3_vec_env import LocomotionVecEnv

        return LocomotionVecEnv(env_params, num_envs, seed)

    def export_extra(self, folder: Path, batch) -> dict[str, Any]:
        """Entries a subclass adds to primitive.json (and files it writes into the library entry)."""
        return {}

    def run_job(self, context: JobContext) -> dict[str, Any]:
        from gaitstack_primitives.torch_setup import import_torch

        torch = import_torch()
        from stable_baselines3.common.vec_env import VecNormalize

        from gaitstack_primitives.training_callback import TrainingCallback

        p, manifest, out = self.p, context.manifest, context.out_dir
        if manifest.controller.spec.name != self.controller_name:
            raise GaitstackError(
                f"{manifest.task.spec.name} writes the policy the controller names; the manifest's "
                f"controller is '{manifest.controller.spec.name}'",
                where="controller.name",
                choices=[self.controller_name],
                fix=f'Set [controller] name = "{self.controller_name}", params = {{ name = "..." }}',
            )
        name = manifest.controller.params.name
        env_params = p.env.model_copy(update={"robot": manifest.robot.spec.name})
        seed = manifest.model.seed
        total = context.budget or p.total_timesteps
        torch.set_num_threads(p.ppo.torch_threads)
        venv = self.make_vec_env(env_params, p.ppo.n_envs, seed)
        state_dir = Path(p.state_dir) if p.state_dir else out / "checkpoint"
        if not context.resume:
            for suffix in ("", ".old", ".tmp"):
                shutil.rmtree(state_dir.with_name(state_dir.name + suffix), ignore_errors=True)
        ckpt = find_training_state(state_dir)
        init = _init_state(p.init_from) if ckpt is None and p.init_from else None
        if ckpt is None:
            shutil.rmtree(out / "tb", ignore_errors=True)
        vecnorm = VecNormalize(
            venv,
            norm_obs=p.ppo.normalize_obs,
            norm_reward=p.ppo.normalize_reward,
            clip_obs=p.ppo.clip_obs,
            gamma=p.ppo.gamma,
        )
        model = build_ppo(p.ppo, vecnorm, seed, out / "tb")
        state: dict[str, Any] = {"curve": [], "wall_s": 0.0}
        start_from = None
        # a different budget extends (or ends) a run: training continues to the new total, and a total
        # already reached just exports the state
        best = BestPolicy()
        if ckpt is not None:
            state, start_from = load_training_state(ckpt, model, vecnorm, venv.batch.rng, best=best), ckpt
        elif init is not None:  # a fine-tune keeps the manifest's seed for its environments
            kept = BestPolicy()
            state = load_training_state(
                init, model, vecnorm, np.random.default_rng(seed), restore_environments=False, best=kept
            )
            start_from = init
            if p.init_policy == "best":
                _start_from_best(kept, model, init)
            _revive_constant_inputs(vecnorm)
        # a reference curriculum's progress travels with a resumed run's state (a fine-tune starts its own)
        saved_blend = state.get("blend") if ckpt is not None else None
        if saved_blend is not None:  # the restored episodes' phase clocks run on the saved blend's cycle
            venv.batch.set_blend(float(saved_blend.get("weight", 0.0)), rescale_phase=False)
        state = {k: state[k] for k in ("curve", "wall_s", "total") if k in state}
        state["total"] = total
        start_steps = int(model.num_timesteps)
        start = time.perf_counter()
        wall_before = float(state.get("wall_s", 0.0))

        state["env"], state["ppo"] = env_params.model_dump(mode="json"), p.ppo.model_dump(mode="json")

        def save() -> None:
            state["wall_s"] = wall_before + time.perf_counter() - start
            save_training_state(state_dir, model, vecnorm, venv.batch.rng, state, best=best)

        evaluation = p.evaluation
        eval_env = (
            self.make_vec_env(env_params, evaluation.episodes, evaluation.seed) if evaluation is not None else None
        )

        im = env_params.imitation
        curriculum = ReferenceCurriculum(im, int(model.num_timesteps), saved_blend) if im.blend_from else None

        def follow_blend(timesteps: int) -> None:  # a reference curriculum: training and held-out envs alike
            assert curriculum is not None
            w = curriculum.advance(timesteps)
            state["blend"] = curriculum.state()
            for env in (venv, eval_env):
                if env is not None:
                    env.batch.set_blend(w)

        def evaluate() -> None:
            assert evaluation is not None and eval_env is not None
            metrics = evaluate_policy(model, vecnorm, eval_env, evaluation.seed, eval_env.batch.max_steps)
            value = score(metrics, evaluation.metric)
            # mid-curriculum the reference is not the library's: such a policy is scored but never kept
            full = eval_env.batch.blend_weight == 1.0
            kept = best.offer(model, vecnorm, model.num_timesteps, value, metrics) if full else False
            if venv.batch.blend_weight < 1.0:
                metrics["blend"] = venv.batch.blend_weight
            if curriculum is not None:
                curriculum.judge(metrics["fell_share"])
            if state["curve"]:
                state["curve"][-1].update({f"eval/{k}": v for k, v in metrics.items()} | {"eval/best": float(kept)})

        callback = TrainingCallback(
            venv,
            out,
            total,
            p.checkpoint_every,
            state,
            save,
            progress=context.progress,
            title=f"train {manifest.name}",
            max_action_std=p.ppo.max_action_std,
            evaluate=evaluate if evaluation is not None else None,
            evaluate_every=evaluation.every if evaluation is not None else None,
            before_rollout=follow_blend if curriculum is not None else None,
        )
        if curriculum is not None:
            follow_blend(start_steps)  # before the first rollout's episodes start
        if total > start_steps:
            model.learn(
                total_timesteps=total - start_steps,
                callback=callback,
                reset_num_timesteps=start_from is None,
                tb_log_name="ppo",
            )
        wall = time.perf_counter() - start
        callback.finish()
        if ckpt is None or model.num_timesteps > start_steps:  # an export-only resume leaves its state as it was
            save()
        library = Path(p.library) if p.library else out / "library"
        last_timesteps = int(model.num_timesteps)
        if best.record is not None:  # the library gets the best evaluated policy, the state keeps the last
            best.apply(model, vecnorm)
        venv.batch.set_blend(1.0)  # the library's reference is the curriculum's end
        folder = self._export(
            library / name, manifest, model, vecnorm, venv, env_params, state, context.budget, best.record
        )
        curve = state["curve"]
        metrics = {
            "primitive": name,
            "folder": str(folder),
            "timesteps": last_timesteps,
            "resumed_from": start_steps,
            "selected": best.record,
            "wall_s": state["wall_s"],
            "samples_per_s": (model.num_timesteps - start_steps) / wall if wall > 0 and total > start_steps else 0.0,
            "first_mean_step_reward": curve[0]["mean_step_reward"] if curve else None,
            "last_mean_step_reward": curve[-1]["mean_step_reward"] if curve else None,
            "last_ep_return": curve[-1]["ep_return"] if curve else None,
            "success": bool(curve),
        }
        return metrics

    def _discount(self, control_dt: float) -> dict[str, float]:
        """This run's gamma, its time horizon, and the method's gamma with the same horizon here."""
        gamma = self.p.ppo.gamma
        out = {"gamma": gamma, "control_hz": 1.0 / control_dt, "horizon_s": control_dt / (1.0 - gamma)}
        ref = self.p.gamma_reference
        if ref:
            g, f = float(ref["gamma"]), float(ref["control_hz"])
            out.update(
                {
                    "method_gamma": g,
                    "method_control_hz": f,
                    "method_horizon_s": 1.0 / (f * (1.0 - g)),
                    "method_gamma_at_this_rate": g ** (f * control_dt),
                }
            )
        return out

    @staticmethod
    def _write_reference(batch, env_params: LocomotionEnvParams, folder: Path) -> dict:
        """The reference cycle on the control grid as ``reference.npz`` (the controller replays it; no
        pickle), and the imitation settings the controller needs, for primitive.json."""
        ref = batch.reference
        np.savez_compressed(
            folder / "reference.npz", q=ref.q, foot_contact=ref.foot_contact, root_height=ref.root_height
        )
        im = env_params.imitation
        return {
            "file": "reference.npz",
            "source": env_params.reference,
            "period_s": ref.period_s,
            "speed": ref.speed,
            "samples": ref.samples,
            "control_dt": ref.control_dt,
            "residual": im.residual,
            "cadence_exponent": im.cadence_exponent,
            "rate_range": list(im.rate_range),
            "stride_exponent": im.stride_exponent,
            "stride_range": list(im.stride_range),
            "stride_joints": list(im.stride_joints),
        }

    def _export(
        self,
        folder: Path,
        manifest,
        model,
        vecnorm,
        venv,
        env_params: LocomotionEnvParams,
        state: dict,
        budget: int | None = None,
        selected: dict | None = None,
    ) -> Path:
        from gaitstack_primitives.policy_export import export_onnx
        from gaitstack_primitives.training_plots import plot_learning_curve

        folder.mkdir(parents=True, exist_ok=True)
        batch = venv.batch
        rms = vecnorm.obs_rms
        mean = rms.mean if vecnorm.norm_obs else np.zeros(batch.obs_spec.size)
        var = rms.var if vecnorm.norm_obs else np.ones(batch.obs_spec.size) - vecnorm.epsilon
        export_onnx(model, mean, var, vecnorm.clip_obs, vecnorm.epsilon, folder / "policy.onnx")
        machine = None
        if env_params.reward_machine:
            machine = {
                "name": env_params.reward_machine.name,
                "min_dwell": env_params.min_dwell,
                "mode": env_params.machine_mode,
                "bonus": env_params.machine_bonus,
                "gamma": env_params.gamma,
            }
        meta = {
            "name": folder.name,
            "robot": batch.robot.name,
            "gait": self.p.gait or (env_params.reward_machine.name if env_params.reward_machine else "free"),
            "reward_machine": machine,
            "observation": batch.obs_spec.as_dict(),
            "action": {
                "joint_names": list(batch.robot.joint_names),
                "q_default": batch.q_default.tolist(),
                "scale": env_params.action_scale,
                "kp": batch.kp.tolist(),
                "kd": batch.kd.tolist(),
            },
            "control_dt": batch.control_dt,
            "physics_dt": env_params.physics_dt,
            "heading": {"gain": env_params.heading_gain, "rate_limit": env_params.heading_rate_limit},
            "height_scan": env_params.height_scan.model_dump(mode="json") if env_params.height_scan else None,
            "transition_pose": self.p.transition_pose,
            "discount": self._discount(batch.control_dt),
            "normalizer": {
                "mean": mean.tolist(),
                "var": var.tolist(),
                "clip": vecnorm.clip_obs,
                "epsilon": vecnorm.epsilon,
            },
            "training": {  # what made it: the manifest as given (its text is the run's train.toml), the state
                "manifest": str(manifest.source) if manifest.source else "train.toml",
                "state": self.p.state_dir,  # the committed, resumable state (None: the run's own checkpoint)
                "timesteps": int(model.num_timesteps),
                "selected": selected,  # the evaluation that chose these weights (None: the last update)
                "randomization": env_params.randomization.model_dump(mode="json"),
                "commands": env_params.commands.model_dump(mode="json"),
                "wall_s": state["wall_s"],
                "seed": manifest.model.seed,
                # with a state of its own the manifest alone continues (or re-exports) it: a budget given to one
                # call, such as an export-only one, is not part of the recipe
                "command": f"gaitstack train {manifest.source or 'train.toml'}"
                + (f" --budget {budget}" if budget and not self.p.state_dir else ""),
            },
        }
        if batch.reference is not None:
            meta["reference"] = self._write_reference(batch, env_params, folder)
        meta.update(self.export_extra(folder, batch))
        (folder / "primitive.json").write_text(json.dumps(meta, indent=1) + "\n")
        (folder / "train.toml").write_text(manifest.text or "")
        write_learning_curve(state["curve"], folder / "learning_curve.csv")
        plot_learning_curve(state["curve"], folder / "learning_curve.png", title=folder.name)
        return folder
