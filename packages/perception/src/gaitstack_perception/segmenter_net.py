"""The segmenter's network (torch, for training and export only; inference runs the ONNX file).

A small U-Net on RGB-D: input (B, 5, H, W) = RGB in [0, 1] minus 0.5, log(1 + depth) / log(1 + 10)
(depth in m, 0 where there is no return), and the validity of the depth (1 / 0). Encoder 4 levels of
two 3x3 conv + batch norm + ReLU (``width`` x 1, 2, 4, 6 channels), max-pool between; decoder with
bilinear upsampling and skip concatenation; two 1x1 heads:

- ``semantic`` (B, 1 + C, H, W): background and the C object classes;
- ``boundary`` (B, 1, H, W): the logit that a pixel lies on the border between two instances;
- with ``instance_heads``: ``center`` (B, 1, H, W), a heat map of the object instances' centres (a
  Gaussian of ``segmenter.CENTER_SIGMA_PX`` around each centroid, regressed), and ``offset`` (B, 2, H, W), on
  object pixels (centroid - pixel) / ``segmenter.OFFSET_SCALE_PX`` in (x, y).

Instances are the connected components of each class's pixels with the boundary removed, grown back
over the boundary; with the instance heads, the countable objects (shelf, hydrant, exit: one shelf is
often several pieces around the boxes on it, and shelves in a row touch) are grouped instead by the
pixels' votes for a centre, as in Panoptic-DeepLab (Cheng et al., CVPR 2020); see
``segmenter.instances_from_logits``. With ``width`` 16 the net has about 0.4 M parameters: 160x120 on
one CPU thread in ~10 ms.
"""

from __future__ import annotations

import torch
from torch import nn

INPUT_CHANNELS = 5


def _block(c_in: int, c_out: int) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(c_in, c_out, 3, padding=1, bias=False),
        nn.BatchNorm2d(c_out),
        nn.ReLU(inplace=True),
        nn.Conv2d(c_out, c_out, 3, padding=1, bias=False),
        nn.BatchNorm2d(c_out),
        nn.ReLU(inplace=True),
    )


class SegmenterNet(nn.Module):
    def __init__(self, n_classes: int, width: int = 16, instance_heads: bool = False) -> None:
        super().__init__()
        c = [width, 2 * width, 4 * width, 6 * width]
        self.enc = nn.ModuleList(
            [_block(INPUT_CHANNELS, c[0]), _block(c[0], c[1]), _block(c[1], c[2]), _block(c[2], c[3])]
        )
        self.dec = nn.ModuleList([_block(c[3] + c[2], c[2]), _block(c[2] + c[1], c[1]), _block(c[1] + c[0], c[0])])
        self.semantic = nn.Conv2d(c[0], 1 + n_classes, 1)
        self.boundary = nn.Conv2d(c[0], 1, 1)
        self.instance_heads = instance_heads
        if instance_heads:
            self.center = nn.Conv2d(c[0], 1, 1)
            self.offset = nn.Conv2d(c[0], 2, 1)
        self.pool = nn.MaxPool2d(2)

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, ...]:
        skips = []
        for k, block in enumerate(self.enc):
            x = block(x if k == 0 else self.pool(x))
            skips.append(x)
        x = skips[-1]
        for block, skip in zip(self.dec, reversed(skips[:-1]), strict=True):
            x = nn.functional.interpolate(x, size=skip.shape[-2:], mode="bilinear", align_corners=False)
            x = block(torch.cat([x, skip], dim=1))
        if self.instance_heads:
            return self.semantic(x), self.boundary(x), self.center(x), self.offset(x)
        return self.semantic(x), self.boundary(x)
