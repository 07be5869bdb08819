"""Maps for the planner tests: generated ones (always), the real ones from GAITSTACK_DATA (skipped
with a reason when absent)."""

from __future__ import annotations

from pathlib import Path

import gaitstack
import numpy as np
import pytest
from PIL import Image

SHARED_MAPS = (gaitstack.data_dir() or Path("/nonexistent-GAITSTACK_DATA")) / "maps"  # GAITSTACK_DATA
REAL_MAPS = {
    "turtlebot3_world": "turtlebot3_world/map.yaml",
    "nav2_depot": "nav2_depot/depot.yaml",
    "lse_arena": "lse_arena/lse_arena.yaml",
}


def write_map(
    folder: Path,
    pixels: np.ndarray,
    name: str = "gen",
    resolution: float = 0.05,
    origin=(0.0, 0.0, 0.0),
    extra: str = "",
    **keys,
) -> Path:
    """Write ``pixels`` (rows, cols) uint8, row 0 = top, as PGM + map_server YAML; returns the YAML."""
    Image.fromarray(pixels.astype(np.uint8), mode="L").save(folder / f"{name}.pgm")
    meta = {
        "image": f"{name}.pgm",
        "resolution": resolution,
        "origin": list(origin),
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
        **keys,
    }
    lines = [f"{k}: {v}" for k, v in meta.items()]
    path = folder / f"{name}.yaml"
    path.write_text("\n".join(lines) + "\n" + extra)
    return path


def random_map(rng: np.random.Generator, rows: int = 120, cols: int = 160, n_boxes: int = 12) -> np.ndarray:
    """A walled room with random rectangular obstacles, as image pixels (254 free, 0 occupied)."""
    img = np.full((rows, cols), 254, dtype=np.uint8)
    img[[0, -1], :] = 0
    img[:, [0, -1]] = 0
    for _ in range(n_boxes):
        h, w = rng.integers(4, rows // 4), rng.integers(4, cols // 4)
        r, c = rng.integers(1, rows - h - 1), rng.integers(1, cols - w - 1)
        img[r : r + h, c : c + w] = 0
    return img


@pytest.fixture
def real_map():
    def get(name: str) -> Path:
        path = SHARED_MAPS / REAL_MAPS[name]
        if not path.is_file():
            pytest.skip(
                f"real map {name} not present at {path} (set GAITSTACK_DATA to the folder holding maps/ to run it)"
            )
        return path

    return get
