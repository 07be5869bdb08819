"""The transformer VAE (torch): a 3-frame proprioceptive window to a 16-dim latent, one decoder per gait
from the latent to the 12 joint torques.

Shapes: window x (B, 3, 23) (frames oldest first, normalised, unexcited channels masked to 0), gait (B,)
long; each frame is embedded to d_model = 69 (the issue's "69": here the embedding width, 3 heads of 23),
plus a learned position per frame; 4 pre-norm encoder layers (nhead 3, feed-forward 256: PyTorch's
default 2048 is 2.6x slower for no gain, shared/notes/tvae.md), the 3 tokens flattened to mu and log
sigma^2 (16 each); decoder g: MLP 16 -> 256 -> 256 -> 12 (ELU). Loss, per sample:

    L = |tau_hat - tau|^2 + beta * KL(N(mu, sigma^2) || N(0, I)),   beta = 0.1 (the paper's)

with torques normalised per joint, the squared error summed over the 12 joints as the KL is over the
16 latent dimensions (averaged instead, the KL weighs 12x more: validation NMSE 0.086 with 3 active
dimensions after 1 M samples).
"""

from __future__ import annotations

import torch
from torch import nn


class TVAE(nn.Module):
    def __init__(
        self,
        frame_dim: int = 23,
        frames: int = 3,
        d_model: int = 69,
        nhead: int = 3,
        layers: int = 4,
        feedforward: int = 256,
        latent: int = 16,
        n_joints: int = 12,
        n_gaits: int = 2,
        decoder_hidden: int = 256,
    ) -> None:
        super().__init__()
        self.frames, self.frame_dim, self.latent, self.n_joints = frames, frame_dim, latent, n_joints
        self.embed = nn.Linear(frame_dim, d_model)
        self.position = nn.Parameter(torch.zeros(frames, d_model))
        layer = nn.TransformerEncoderLayer(
            d_model, nhead, feedforward, dropout=0.0, activation="gelu", batch_first=True, norm_first=True
        )
        self.encoder = nn.TransformerEncoder(layer, layers, enable_nested_tensor=False)
        self.norm = nn.LayerNorm(d_model)
        self.to_stats = nn.Linear(frames * d_model, 2 * latent)
        self.decoders = nn.ModuleList(
            [
                nn.Sequential(
                    nn.Linear(latent, decoder_hidden),
                    nn.ELU(),
                    nn.Linear(decoder_hidden, decoder_hidden),
                    nn.ELU(),
                    nn.Linear(decoder_hidden, n_joints),
                )
                for _ in range(n_gaits)
            ]
        )

    def encode(self, window: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(mu (B, z), log sigma^2 (B, z)) of windows (B, frames, frame_dim)."""
        h = self.encoder(self.embed(window) + self.position)
        stats = self.to_stats(self.norm(h).flatten(1))
        mu, logvar = stats.chunk(2, dim=1)
        return mu, logvar.clamp(-12.0, 6.0)

    def decode(self, z: torch.Tensor, gait: torch.Tensor) -> torch.Tensor:
        """Torques (B, n_joints) of latents (B, z) under each sample's gait decoder (B,) long."""
        every = torch.stack([d(z) for d in self.decoders], dim=1)  # (B, gaits, joints)
        return every[torch.arange(len(z)), gait]

    def forward(self, window: torch.Tensor, gait: torch.Tensor, sample: bool = True):
        mu, logvar = self.encode(window)
        z = mu + torch.randn_like(mu) * torch.exp(0.5 * logvar) if sample else mu
        return self.decode(z, gait), mu, logvar


def tvae_loss(
    tau_hat, tau, mu, logvar, beta: float, joint_sum: bool = True
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(loss, reconstruction MSE per joint, KL) averaged over the batch (torques normalised). The loss's
    reconstruction term sums the squared errors over the joints (a Gaussian likelihood's, as the KL sums
    over the latent dimensions); ``joint_sum=False`` averages them, a 12x heavier KL."""
    squared = (tau_hat - tau) ** 2
    reconstruction = squared.sum(dim=1) if joint_sum else squared.mean(dim=1)
    kl = 0.5 * (mu**2 + logvar.exp() - 1.0 - logvar).sum(dim=1)
    return (reconstruction + beta * kl).mean(), squared.mean(), kl.mean()
