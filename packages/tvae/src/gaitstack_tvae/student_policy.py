"""The student policy (torch): onboard inputs only, a GRU, the teacher's 29-dim latent action out.

Inputs per control step: proprioception p (B, P) (the teacher's observation without its privileged blocks:
base height, base linear velocity, height scan), a depth image (B, 24, 32) (distance / far), the terrain
lidar (B, 45) [m]. Network: depth -> conv 16 @ 5x5 stride 2 -> conv 32 @ 3x3 stride 2 -> conv 32 @ 3x3
stride 2 -> linear to 32 features (the method's "CNN to 32 features"), ELU; [p, depth features, lidar] ->
linear 256 -> ELU -> GRU (hidden 128) -> linear 128 -> ELU -> linear 29. Proprioception and lidar are
normalised inside the network by statistics fixed at the first DAgger iteration (mean, std of the first
rollout), so the exported ONNX graph takes raw inputs.
"""

from __future__ import annotations

import torch
from torch import nn


class StudentNet(nn.Module):
    def __init__(self, proprio: int, lidar: int, rows: int, cols: int, actions: int, hidden: int = 128) -> None:
        super().__init__()
        self.proprio, self.lidar, self.rows, self.cols, self.actions, self.hidden = (
            proprio,
            lidar,
            rows,
            cols,
            actions,
            hidden,
        )
        self.cnn = nn.Sequential(
            nn.Conv2d(1, 16, 5, stride=2, padding=2),
            nn.ELU(),
            nn.Conv2d(16, 32, 3, stride=2, padding=1),
            nn.ELU(),
            nn.Conv2d(32, 32, 3, stride=2, padding=1),
            nn.ELU(),
            nn.Flatten(),
        )
        with torch.no_grad():
            flat = self.cnn(torch.zeros(1, 1, rows, cols)).shape[1]
        self.depth_features = nn.Sequential(nn.Linear(flat, 32), nn.ELU())
        self.embed = nn.Sequential(nn.Linear(proprio + 32 + lidar, 256), nn.ELU())
        self.gru = nn.GRU(256, hidden, batch_first=True)
        self.head = nn.Sequential(nn.Linear(hidden, 128), nn.ELU(), nn.Linear(128, actions))
        self.register_buffer("p_mean", torch.zeros(proprio))
        self.register_buffer("p_std", torch.ones(proprio))
        self.register_buffer("l_mean", torch.zeros(lidar))
        self.register_buffer("l_std", torch.ones(lidar))

    def forward(
        self,
        proprio: torch.Tensor,
        depth: torch.Tensor,
        lidar: torch.Tensor,
        h: torch.Tensor,
        starts: torch.Tensor | None = None,
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Sequences: proprio (B, T, P), depth (B, T, rows, cols), lidar (B, T, L), h (1, B, hidden) ->
        (actions (B, T, A), h (1, B, hidden)). ``starts`` (B, T) bool: an episode starts at step t (the hidden
        state is zeroed before it)."""
        B, T = proprio.shape[:2]
        d = self.depth_features(self.cnn(depth.reshape(B * T, 1, self.rows, self.cols))).reshape(B, T, 32)
        p = (proprio - self.p_mean) / self.p_std
        li = (lidar - self.l_mean) / self.l_std
        x = self.embed(torch.cat([p, d, li], dim=-1))
        if starts is None:
            y, h = self.gru(x, h)
            return self.head(y), h
        outputs = []
        for t in range(T):
            h = h * (~starts[:, t]).to(h.dtype)[None, :, None]
            y, h = self.gru(x[:, t : t + 1], h)
            outputs.append(y)
        return self.head(torch.cat(outputs, dim=1)), h

    def initial_state(self, batch: int) -> torch.Tensor:
        return torch.zeros(1, batch, self.hidden)


class StudentStep(nn.Module):
    """One control step of the student for ONNX: (proprio (B, P), depth (B, rows, cols), lidar (B, L),
    h (1, B, hidden)) -> (action (B, A) clipped to [-1, 1], h)."""

    def __init__(self, net: StudentNet) -> None:
        super().__init__()
        self.net = net

    def forward(self, proprio, depth, lidar, h):
        a, h = self.net(proprio[:, None], depth[:, None], lidar[:, None], h)
        return torch.clamp(a[:, 0], -1.0, 1.0), h
