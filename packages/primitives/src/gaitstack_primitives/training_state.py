"""The resumable state of a PPO training, without pickle: small enough to commit, safe to load.

A folder::

    tensors.safetensors   policy parameters (``policy.<name>``), Adam moments
                          (``optim.<param index>.<exp_avg|exp_avg_sq|step>``), torch's RNG state,
                          the best evaluated policy's parameters (``best.policy.<name>``, if any)
    normalizer.npz        VecNormalize running statistics: obs mean/var/count, return mean/var/count,
                          the discounted returns of the running episodes
    learning_curve.csv.gz the learning curve so far, one row per rollout
    environments.npz      every environment's MuJoCo state and episode bookkeeping, and the last
                          observation PPO acts on (exact resume: the run continues as if never stopped)
    state.json            sample count, update count, wall time, the environment RNG's bit-generator
                          state, Adam's param-group settings, the environment and PPO settings, format

SB3's own ``model.save`` zip and ``VecNormalize.save`` use (cloud)pickle, which runs code when a
file someone handed over is loaded; safetensors and ``np.load(allow_pickle=False)`` do not. The
state is written after a PPO update and after that rollout's learning-curve row (at the start of
the next rollout), so a resume continues exactly after the last update: no rollout is lost.
Written atomically: ``<folder>.tmp`` replaces ``<folder>`` by renames (a kill leaves a complete
``<folder>`` or ``<folder>.old``).

A resume therefore continues bit-identically: the same learning curve and the same policy as a run
that was never stopped (tested). States written before environments.npz existed resume with fresh
episodes.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np
from gaitstack import GaitstackError

FORMAT = "gaitstack-training-state/1"
FILES = ("tensors.safetensors", "normalizer.npz", "state.json")


def save_training_state(
    folder: Path, model, vecnorm, batch_rng: np.random.Generator, state: dict[str, Any], best=None
) -> None:
    """Write ``model`` (SB3 PPO), ``vecnorm`` (VecNormalize), the env RNG and ``state`` (JSON-able:
    curve, wall_s, ...) atomically into ``folder``; ``best`` (a ``policy_evaluation.BestPolicy``)
    adds the best evaluated policy (``best.policy.*`` tensors, ``best_obs_*`` statistics)."""
    import torch
    from safetensors.torch import save_file

    folder = Path(folder)
    tmp, old = folder.with_name(folder.name + ".tmp"), folder.with_name(folder.name + ".old")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    tensors: dict[str, torch.Tensor] = {
        f"policy.{k}": v.detach().cpu().contiguous() for k, v in model.policy.state_dict().items()
    }
    opt = model.policy.optimizer.state_dict()
    for idx, entry in opt["state"].items():
        for key, value in entry.items():
            t = value if isinstance(value, torch.Tensor) else torch.tensor(float(value))
            tensors[f"optim.{idx}.{key}"] = t.detach().cpu().contiguous()
    tensors["rng.torch"] = torch.get_rng_state()
    has_best = best is not None and best.record is not None
    if has_best:
        tensors.update({f"best.policy.{k}": v.detach().cpu().contiguous() for k, v in best.tensors.items()})
    save_file(tensors, str(tmp / "tensors.safetensors"))
    venv = vecnorm.venv
    if hasattr(venv, "get_state") and model._last_obs is not None:
        envs = venv.get_state()
        envs["sb3/last_obs"] = np.asarray(model._last_obs)
        envs["sb3/last_episode_starts"] = np.asarray(model._last_episode_starts)
        envs["vecnorm/old_obs"] = np.asarray(vecnorm.old_obs) if vecnorm.old_obs is not None else np.zeros(0)
        envs["vecnorm/old_reward"] = np.asarray(vecnorm.old_reward) if vecnorm.old_reward is not None else np.zeros(0)
        np.savez(tmp / "environments.npz", **envs)
    obs, ret = vecnorm.obs_rms, vecnorm.ret_rms
    np.savez(
        tmp / "normalizer.npz",
        obs_mean=obs.mean,
        obs_var=obs.var,
        obs_count=np.array(obs.count),
        ret_mean=np.asarray(ret.mean),
        ret_var=np.asarray(ret.var),
        ret_count=np.array(ret.count),
        returns=np.asarray(vecnorm.returns),
        **({"best_obs_mean": best.obs_mean, "best_obs_var": best.obs_var} if has_best else {}),
    )
    from gaitstack_primitives.learning_curve_csv import write_learning_curve

    write_learning_curve(state.get("curve", []), tmp / "learning_curve.csv.gz")
    meta = {k: v for k, v in state.items() if k != "curve"}
    if has_best:
        meta["best"] = best.record
    meta.update(
        {
            "format": FORMAT,
            "num_timesteps": int(model.num_timesteps),
            "n_updates": int(model._n_updates),
            "param_groups": opt["param_groups"],
            "env_rng": batch_rng.bit_generator.state,
            "numpy_global_rng": _numpy_global_state(),  # SB3 shuffles PPO minibatches with it
            "python_rng": _python_state(),
        }
    )
    (tmp / "state.json").write_text(json.dumps(meta, default=_json_default))
    shutil.rmtree(old, ignore_errors=True)
    if folder.exists():
        os.replace(folder, old)
    os.replace(tmp, folder)
    shutil.rmtree(old, ignore_errors=True)


def _numpy_global_state() -> list:
    """numpy's legacy global RNG as JSON."""
    name, keys, pos, has_gauss, gauss = np.random.get_state()
    return [name, keys.tolist(), int(pos), int(has_gauss), float(gauss)]


def _python_state() -> list:
    import random

    version, internal, gauss = random.getstate()
    return [version, list(internal), gauss]


def _restore_global_rngs(meta: dict) -> None:
    import random

    if "numpy_global_rng" in meta:
        name, keys, pos, has_gauss, gauss = meta["numpy_global_rng"]
        np.random.set_state((name, np.asarray(keys, dtype=np.uint32), pos, has_gauss, gauss))
    if "python_rng" in meta:
        version, internal, gauss = meta["python_rng"]
        random.setstate((version, tuple(internal), gauss))


def _json_default(value):
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    raise TypeError(f"not JSON-able: {type(value)}")


def find_training_state(folder: Path) -> Path | None:
    """``folder`` or its ``.old`` sibling, whichever holds a complete state (None: neither)."""
    folder = Path(folder)
    for candidate in (folder, folder.with_name(folder.name + ".old")):
        if all((candidate / f).is_file() for f in FILES):
            return candidate
    return None


def load_training_state(
    folder: Path, model, vecnorm, batch_rng: np.random.Generator, restore_environments: bool = True, best=None
) -> dict[str, Any]:
    """Restore into a freshly built ``model`` / ``vecnorm`` (same architecture and sizes) what
    :func:`save_training_state` wrote; returns the JSON state. Mismatches are clear errors.
    ``restore_environments=False`` (a fine-tune into other environments) keeps the new ones.
    ``best`` (a ``BestPolicy``) receives the saved best evaluated policy, if there is one."""
    import torch
    from safetensors.torch import load_file

    from gaitstack_primitives.learning_curve_csv import read_learning_curve

    folder = Path(folder)
    meta = json.loads((folder / "state.json").read_text())
    curve_file = folder / "learning_curve.csv.gz"
    if "curve" not in meta:  # states written before the curve moved out of state.json carry it inline
        meta["curve"] = read_learning_curve(curve_file) if curve_file.is_file() else []
    if meta.get("format") != FORMAT:
        raise GaitstackError(
            f"'{folder}' holds training state format {meta.get('format')!r}, expected {FORMAT}",
            where=str(folder),
            fix="Start over with --fresh, or resume with the gaitstack that wrote it",
        )
    tensors = load_file(str(folder / "tensors.safetensors"))
    policy = {k[len("policy.") :]: v for k, v in tensors.items() if k.startswith("policy.")}
    own = model.policy.state_dict()
    wrong = sorted(k for k in own if k not in policy or policy[k].shape != own[k].shape)
    if wrong:
        raise GaitstackError(
            f"the saved policy does not fit this manifest's network (differs at {wrong[:4]})",
            where=str(folder),
            fix="Resume with the manifest that started the run (net_arch, "
            "observation, robot), or start over with --fresh",
        )
    model.policy.load_state_dict(policy)
    opt_state: dict[int, dict[str, Any]] = {}
    for key, value in tensors.items():
        if key.startswith("optim."):
            _, idx, name = key.split(".", 2)
            opt_state.setdefault(int(idx), {})[name] = value
    model.policy.optimizer.load_state_dict({"state": opt_state, "param_groups": meta["param_groups"]})
    torch.set_rng_state(tensors["rng.torch"])
    with np.load(folder / "normalizer.npz", allow_pickle=False) as z:
        if z["obs_mean"].shape != vecnorm.obs_rms.mean.shape:
            raise GaitstackError(
                f"saved observation normaliser has {z['obs_mean'].shape} inputs, the environment "
                f"{vecnorm.obs_rms.mean.shape}",
                where=str(folder),
            )
        vecnorm.obs_rms.mean, vecnorm.obs_rms.var = z["obs_mean"].copy(), z["obs_var"].copy()
        vecnorm.obs_rms.count = float(z["obs_count"])
        vecnorm.ret_rms.mean, vecnorm.ret_rms.var = z["ret_mean"].copy(), z["ret_var"].copy()
        vecnorm.ret_rms.count = float(z["ret_count"])
        if z["returns"].shape == np.shape(vecnorm.returns):
            vecnorm.returns = z["returns"].copy()
        if best is not None and "best" in meta and "best_obs_mean" in z.files:
            best.record = meta["best"]
            best.tensors = {k[len("best.policy.") :]: v for k, v in tensors.items() if k.startswith("best.policy.")}
            best.obs_mean, best.obs_var = z["best_obs_mean"].copy(), z["best_obs_var"].copy()
    batch_rng.bit_generator.state = meta["env_rng"]
    if restore_environments:
        _restore_global_rngs(meta)
    envs_file = folder / "environments.npz"
    venv = vecnorm.venv
    if envs_file.is_file() and hasattr(venv, "set_state") and restore_environments:
        with np.load(envs_file, allow_pickle=False) as z:
            envs = {k: z[k] for k in z.files}
        venv.set_state(envs)
        model._last_obs = envs["sb3/last_obs"]
        model._last_episode_starts = envs["sb3/last_episode_starts"]
        if envs["vecnorm/old_obs"].size:
            vecnorm.old_obs, vecnorm.old_reward = envs["vecnorm/old_obs"], envs["vecnorm/old_reward"]
    model.num_timesteps = int(meta["num_timesteps"])
    model._n_updates = int(meta["n_updates"])
    return meta
