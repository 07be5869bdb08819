"""Import torch for CPU training without triton.

torch imports triton (its GPU kernel compiler) lazily, the first time an optimiser or exporter
touches ``torch._dynamo``. triton's compiled extension carries its own LLVM, and in a process that
has already loaded Mesa's software OpenGL (llvmpipe, which MuJoCo's offscreen EGL rendering uses on
a machine without a GPU) the two LLVMs clash and the process dies with a segmentation fault. On a
machine with no CUDA device triton is never used, so it is marked unavailable (``torch`` then
reports no triton and carries on); with a GPU nothing changes.
"""

from __future__ import annotations

import sys


def import_torch():
    import torch

    if "triton" not in sys.modules and not torch.cuda.is_available():
        sys.modules["triton"] = None  # type: ignore[assignment]  # import triton -> ImportError
    return torch
