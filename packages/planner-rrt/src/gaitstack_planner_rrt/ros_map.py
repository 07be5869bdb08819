"""Load ROS map_server maps (YAML + image) cell for cell as ROS 1's ``map_server`` does.

YAML keys: ``image`` (path, relative to the YAML), ``resolution`` [m/cell], ``origin`` [x, y, yaw],
``negate`` (0/1), ``occupied_thresh``, ``free_thresh``, optional ``mode`` (trinary by default,
scale, raw). For each pixel with channel average ``p`` (integer division, as map_server; alpha
channels are not averaged)::

    p   = 255 - p                         if negate
    raw:      value = p
    occ = (255 - p) / 255
    occ > occupied_thresh  -> 100
    occ < free_thresh      -> 0
    trinary (or alpha 0)   -> -1
    scale:    value = int(1 + 98 (occ - free_thresh) / (occupied_thresh - free_thresh))

and the image's row 0 (top) becomes the grid's last row (largest y).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from gaitstack import GaitstackError
from PIL import Image

from gaitstack_planner_rrt.occupancy_grid import OccupancyGrid

REQUIRED = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
MODES = ("trinary", "scale", "raw")


def _number(meta: dict, key: str, path: Path) -> float:
    """meta[key] as a finite float, or a GaitstackError naming the key."""
    value = meta[key]
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise GaitstackError(f"{key} must be a number, got {value!r}", where=f"{path}: {key}") from None
    if not np.isfinite(out):
        raise GaitstackError(f"{key} must be finite, got {value!r}", where=f"{path}: {key}")
    return out


@dataclass(frozen=True)
class MapMeta:
    """A map_server YAML's values, checked; ``image`` is the resolved image path (it exists)."""

    path: Path
    image: Path
    resolution: float
    origin: tuple[float, float, float]
    negate: bool
    mode: str
    occupied_thresh: float
    free_thresh: float


def load_map(yaml_path: str | Path) -> OccupancyGrid:
    """The occupancy grid of a map_server map (YAML + image), rows flipped so that row 0 is y = origin."""
    meta = load_map_meta(yaml_path)
    try:
        image = Image.open(meta.image)
        image.load()
    except Exception as exc:
        raise GaitstackError(f"cannot read map image: {exc}", where=str(meta.image)) from None
    data = map_server_values(
        np.asarray(image), image.mode, meta.negate, meta.mode, meta.occupied_thresh, meta.free_thresh
    )
    return OccupancyGrid(np.flipud(data), meta.resolution, meta.origin, str(meta.path))


def load_map_meta(yaml_path: str | Path) -> MapMeta:
    """The YAML of a map_server map, checked (every key, and that its image exists), without reading
    the image: what manifest validation runs."""
    path = Path(yaml_path)
    if not path.is_file():
        raise GaitstackError(f"map file '{path}' does not exist", where="map", fix="Give the map's YAML file")
    try:
        meta = yaml.safe_load(path.read_bytes().decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise GaitstackError(f"not UTF-8 text ({exc.reason} at byte {exc.start})", where=str(path)) from None
    except (yaml.YAMLError, RecursionError) as exc:
        raise GaitstackError(f"malformed YAML: {exc}".replace("\n", " "), where=str(path)) from None
    if not isinstance(meta, dict):
        raise GaitstackError("map YAML must be a mapping of keys", where=str(path), choices=REQUIRED)
    missing = [k for k in REQUIRED if k not in meta]
    if missing:
        raise GaitstackError(
            f"map YAML lacks required keys {missing}",
            where=str(path),
            choices=REQUIRED,
            fix="map_server maps need image, resolution, origin, negate, occupied_thresh, free_thresh",
        )
    mode = str(meta.get("mode", "trinary")).lower()
    if mode not in MODES:
        raise GaitstackError(f"unknown mode '{mode}'", where=f"{path}: mode", choices=MODES, got=mode)
    occ_th, free_th = _number(meta, "occupied_thresh", path), _number(meta, "free_thresh", path)
    if not (0.0 <= free_th <= 1.0 and 0.0 <= occ_th <= 1.0):
        raise GaitstackError(
            f"thresholds must lie in [0, 1], got free_thresh {free_th}, occupied_thresh {occ_th}", where=str(path)
        )
    if free_th >= occ_th:
        raise GaitstackError(f"free_thresh ({free_th}) must be below occupied_thresh ({occ_th})", where=str(path))
    resolution = _number(meta, "resolution", path)
    if resolution <= 0:
        raise GaitstackError(f"resolution must be positive, got {resolution}", where=f"{path}: resolution")
    origin = meta["origin"]
    if not (isinstance(origin, (list, tuple)) and len(origin) == 3):
        raise GaitstackError(f"origin must be [x, y, yaw], got {origin!r}", where=f"{path}: origin")
    origin = [_number({"origin": v}, "origin", path) for v in origin]
    if meta["negate"] not in (0, 1) or isinstance(meta["negate"], float):
        raise GaitstackError(f"negate must be 0 or 1, got {meta['negate']!r}", where=f"{path}: negate")
    negate = bool(meta["negate"])
    image_path = (path.parent / str(meta["image"])).resolve()
    if not image_path.is_file():
        raise GaitstackError(
            f"map image '{meta['image']}' does not exist (looked for {image_path})", where=f"{path}: image"
        )
    return MapMeta(path, image_path, resolution, (origin[0], origin[1], origin[2]), negate, mode, occ_th, free_th)


def map_server_values(
    pixels: np.ndarray, image_mode: str, negate: bool, mode: str, occ_th: float, free_th: float
) -> np.ndarray:
    """ROS values (rows, cols) int8 of image pixels in image row order (row 0 = top).

    map_server's rule per pixel: the channel average ``avg`` (alpha excluded), ``255 - avg`` when
    ``negate``; ``raw`` keeps that byte; otherwise ``occ = (255 - avg) / 255`` gives 100 above
    ``occupied_thresh``, 0 below ``free_thresh`` and in between -1 (trinary) or
    ``1 + 98 (occ - free) / (occ_thr - free)`` truncated (scale, where a transparent pixel is -1).
    The value depends only on ``avg`` (and alpha), so it is tabulated over the 256 averages and
    looked up: one byte per cell of working memory, which an 8000 x 8000 map needs.
    """
    has_alpha = image_mode in ("LA", "RGBA", "PA")
    if pixels.ndim == 2:
        avg = pixels.astype(np.uint8, copy=False)
        alpha = None
    else:
        channels = pixels.shape[2] - 1 if has_alpha else pixels.shape[2]
        total = np.zeros(pixels.shape[:2], dtype=np.uint16)
        for c in range(channels):
            total += pixels[..., c]
        avg = (total // channels).astype(np.uint8)
        del total
        alpha = pixels[..., -1] if has_alpha else None
    return (
        _lookup_table(negate, mode, occ_th, free_th, transparent=False)[avg]
        if alpha is None or mode != "scale"
        else np.where(
            alpha < 1,
            _lookup_table(negate, mode, occ_th, free_th, transparent=True)[avg],
            _lookup_table(negate, mode, occ_th, free_th, transparent=False)[avg],
        )
    )


def _lookup_table(negate: bool, mode: str, occ_th: float, free_th: float, *, transparent: bool) -> np.ndarray:
    """(256,) int8: the ROS value of each channel average (map_server's rule, see map_server_values)."""
    avg = np.arange(256, dtype=np.int64)
    if negate:
        avg = 255 - avg
    if mode == "raw":
        return avg.astype(np.uint8).view(np.int8)  # map_server stores the byte into int8 data
    occ = (255 - avg) / 255.0
    ratio = (occ - free_th) / (occ_th - free_th)
    out = (1 + 98 * ratio).astype(np.int64).clip(-128, 127).astype(np.int8)  # C cast: truncation towards zero
    middle = (occ <= occ_th) & (occ >= free_th)
    if mode == "trinary" or transparent:
        out[middle] = -1
    out[occ > occ_th] = 100
    out[occ < free_th] = 0
    return out
