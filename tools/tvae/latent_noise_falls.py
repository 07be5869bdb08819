"""How much exploration noise the latent-action environment tolerates before a1 falls: zero-mean Gaussian actions of
std sigma on all 29 dims (the gait pinned to trot), 16 robots for 2 s, per latent scale and sigma. It sets the latent
PPO's initial action std (``ppo.log_std_init``): a policy whose noise topples the robot at once learns nothing else.

    uv run python tools/tvae/latent_noise_falls.py [--manifest integration/manifests/train-a1-latent-adaptive.toml]
"""

from __future__ import annotations

import argparse

import numpy as np


def main() -> None:
    import gaitstack
    from gaitstack_tvae.latent_action_batch import LatentActionBatch

    parser = argparse.ArgumentParser()
    parser.add_argument("--manifest", default="integration/manifests/train-a1-latent-adaptive.toml")
    parser.add_argument("--scales", type=float, nargs="*", default=[3.0, 1.5])
    parser.add_argument("--stds", type=float, nargs="*", default=[0.37, 0.13, 0.05])
    args = parser.parse_args()
    manifest = gaitstack.load_manifest(args.manifest)
    env = manifest.task.params.env.model_copy(update={"robot": manifest.robot.spec.name})
    print("| latent scale | action std | falls in 2 s (16 robots) | median steps to the end |")
    print("|---|---|---|---|")
    for scale in args.scales:
        latent = manifest.task.params.latent.model_copy(update={"latent_scale": scale})
        for std in args.stds:
            batch = LatentActionBatch(env, latent, 16, 0)
            batch.reset()
            rng = np.random.default_rng(0)
            fell, end = np.zeros(16, bool), np.full(16, 100)
            for k in range(100):
                a = rng.normal(0.0, std, (16, batch.action_dim))
                a[:, -1] = -1.0  # trot
                terminated = batch.step(a)[2]
                end[terminated & ~fell] = k
                fell |= terminated
            print(f"| {scale} | {std} | {fell.sum()}/16 | {np.median(end):.0f} |")


if __name__ == "__main__":
    main()
