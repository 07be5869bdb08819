"""Training samples per second of the TVAE (the issue's sizes: 3 x 23 inputs, d_model 69, 3 heads, 4 layers,
ff 256, z 16, two decoders), on one torch thread and on two, in alternating rounds of the same process.

    uv run python tools/bench/bench_tvae.py [--steps 60] [--rounds 5] [--batch 256]

A step is a forward pass, the loss, the backward pass and an AdamW update on a random minibatch of
normalised windows, as ``tvae-train`` does.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np


def main() -> None:
    import torch
    from gaitstack_tvae.tvae_model import TVAE, tvae_loss

    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=60)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--batch", type=int, default=256)
    args = parser.parse_args()
    torch.manual_seed(0)
    model = TVAE()
    optimiser = torch.optim.AdamW(model.parameters(), lr=1e-3)
    x = torch.randn(args.batch, 3, 23)
    y = torch.randn(args.batch, 12)
    g = torch.randint(0, 2, (args.batch,))
    params = sum(t.numel() for t in model.parameters())
    print(f"machine: {platform.machine()}, torch {torch.__version__}; TVAE {params} parameters, batch {args.batch}\n")

    def block(threads: int) -> float:
        torch.set_num_threads(threads)
        start = time.perf_counter()
        for _ in range(args.steps):
            tau_hat, mu, logvar = model(x, g)
            loss, _, _ = tvae_loss(tau_hat, y, mu, logvar, 0.1)
            optimiser.zero_grad(set_to_none=True)
            loss.backward()
            optimiser.step()
        return args.steps * args.batch / (time.perf_counter() - start)

    block(1)  # warm-up
    rates: dict[int, list[float]] = {1: [], 2: []}
    for _ in range(args.rounds):
        for threads in (1, 2):
            rates[threads].append(block(threads))
    print("| torch threads | samples/s, median (range) of the rounds |")
    print("|---|---|")
    for threads, r in rates.items():
        print(f"| {threads} | {np.median(r):.0f} ({min(r):.0f}-{max(r):.0f}) |")
    print(f"\ntwo threads / one: {np.median(rates[2]) / np.median(rates[1]):.2f}x")


if __name__ == "__main__":
    main()
