"""One thread for OpenCV, BLAS and torch by default: on small frames more threads are slower here
(two threads measured 3-10x slower for the segmenter on this kind of 2-core machine)."""

from __future__ import annotations

import os


def pin_threads(count: int | None = None) -> int:
    """Limit OpenCV, the BLAS libraries and torch (if imported) to ``count`` threads (default: the
    ``GAITSTACK_PERCEPTION_THREADS`` environment variable, else 1); returns the count."""
    count = count or int(os.environ.get("GAITSTACK_PERCEPTION_THREADS", "1"))
    import cv2
    from threadpoolctl import threadpool_limits

    cv2.setNumThreads(count)
    threadpool_limits(count)
    import sys

    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(count)
    return count
