"""``tvae-latent-ppo``: latent-action PPO on the frozen TVAE (phase 2 of the method), and its baselines.

The ``train-primitive`` job (gaitstack-primitives: SB3's PPO, VecNormalize, checkpoints into a committed
``state_dir``, held-out evaluations keeping the best, the terrain curriculum of its environment) on the
latent-action environment (:mod:`gaitstack_tvae.latent_action_batch`): the action is a latent (16), an
auxiliary action (12) and a gait logit (1) through the TVAE's decoders and the torque law
``tau = tau_dec + kp (q_pose - q + 0.2 a_aux) - kd qdot``. ``latent.gait_mode`` pins the gait for the
fixed-trot and fixed-bound baselines (the same policy and samples, the logit ignored); the plain
joint-target baseline is an ordinary ``train-primitive`` manifest on the same environment.

Result: a library entry for the ``latent-policy`` controller: policy.onnx, primitive.json (with a
``latent`` section: the map's settings) and copies of the decoders it drives (decoder_<gait>.onnx) with
their record (tvae.json).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from gaitstack_primitives.env_params import LocomotionEnvParams
from gaitstack_primitives.train_job import TrainPrimitive, TrainPrimitiveParams
from pydantic import Field

from gaitstack_tvae.latent_action import LatentActionParams, copy_tvae_files


class LatentPPOParams(TrainPrimitiveParams):
    latent: LatentActionParams = Field(
        default_factory=LatentActionParams,
        description="the latent action: TVAE, gait mode (adaptive or a pinned baseline), scales, torque law, KL weight",
    )


class LatentPPOJob(TrainPrimitive):
    controller_name = "latent-policy"

    def __init__(self, params: LatentPPOParams) -> None:
        super().__init__(params)
        self.p: LatentPPOParams = params

    def make_vec_env(self, env_params: LocomotionEnvParams, num_envs: int, seed: int):
        from gaitstack_primitives.sb3_vec_env import LocomotionVecEnv

        from gaitstack_tvae.latent_action_batch import LatentActionBatch

        batch = LatentActionBatch(env_params, self.p.latent, num_envs, seed)
        return LocomotionVecEnv(env_params, num_envs, seed, batch=batch)

    def export_extra(self, folder: Path, batch) -> dict[str, Any]:
        latent = batch.latent_map
        copy_tvae_files(latent.folder, folder, latent.decoders)
        return {"latent": latent.describe(), "gait": f"latent-{latent.p.gait_mode}"}
