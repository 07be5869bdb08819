"""``depth-geometry``: the terrain ahead from one depth image, by geometry alone (no learning).

1. Back-project the depth image into the heading frame with the camera's nominal mount
   (``CameraModel.back_project``); dropped-out pixels (0 m) and sky (inf) are ignored.
2. Re-level the floor: RANSAC plane fit ``z = a x + b y + c`` on points ``near_x`` ahead, with a tilt
   prior (normal within ``max_tilt_deg`` of vertical, offset within ``max_offset`` m of 0; without the
   prior RANSAC locks onto a ramp at its foot), refined by least squares on its inliers; every point
   is then expressed relative to that plane, which removes an unknown mount tilt.
3. A height map of ``cell`` m cells ahead: per cell the lowest point (the ground layer) and the lowest
   point more than ``overhead_gap`` m above that (overhead clearance).
4. The corridor profile (cells within ``corridor_half_width`` of the heading): ground height and
   overhead clearance per x bin. The class: ``passage`` if the clearance is below ``passage_clearance``
   over ``passage_bins`` consecutive bins; else ``flat`` if the ground never rises ``rise_threshold``
   m; else ``stairs`` when its rise is made of jumps (adjacent bins differing by more than
   ``jump_threshold`` carry most of it), ``slope`` when it is smooth. The boundary: where the
   clearance drops (passage), where the fitted ramp line crosses the floor (slope: the last-floor-bin
   rule is biased by half a bin and the ramp's first centimetres), the first raised bin (stairs).
5. The passable region: cells with a ground layer, a local height range under ``max_roughness`` m, an
   inclination under ``max_incline_deg``, no overhead within ``min_headroom`` m, connected to the cells
   in front of the robot through neighbour steps of at most ``max_step`` m; a pixel is passable when
   its point lies within ``surface_band`` m of its passable cell's ground (or of a step edge's top).
   OpenCV does the connected components, the removal of specks under 4 cells and a closing of the
   pixel mask.

Confidence: a squashed margin of the deciding quantity (how far the clearance is under the passage
bound, how far the rise is over the flat bound, how clearly the rise is jumps or smooth), in [0.5, 1].
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import cv2
import numpy as np
from gaitstack import InstanceMask, Params, TerrainEstimate
from pydantic import Field

from gaitstack_perception.camera_model import CameraModel, upward_facing


class DepthGeometryParams(Params):
    cell: float = Field(0.05, gt=0, le=0.5, description="height-map cell [m]")
    range_x: float = Field(4.5, gt=0.5, le=20, description="how far ahead the map reaches [m]")
    half_width: float = Field(2.0, gt=0.2, le=10, description="map half width [m]")
    corridor_half_width: float = Field(0.4, gt=0, description="half width of the corridor profile [m]")
    near_x: tuple[float, float] = Field((0.3, 3.0), description="x range of the floor fit [m]")
    floor_depth: float = Field(
        1.0, gt=0, description="the floor fit uses points this far beyond the nearest one seen [m]"
    )
    max_tilt_deg: float = Field(
        4.0, gt=0, le=45, description="tilt prior of the floor plane [deg]: above the mount's error, below ramps"
    )
    max_offset: float = Field(
        0.03,
        gt=0,
        description="height prior of the floor plane at the robot [m]: a mis-tilted mount rotates the floor "
        "about the camera, which moves it there by only h (1 - cos tilt)",
    )
    ransac_iterations: int = Field(60, ge=1, description="RANSAC hypotheses")
    inlier_band: float = Field(0.03, gt=0, description="RANSAC inlier distance [m]")
    overhead_gap: float = Field(0.3, gt=0, description="points this far above the ground count as overhead [m]")
    passage_clearance: float = Field(1.75, gt=0, description="overhead clearance below this is a passage [m]")
    passage_bins: int = Field(3, ge=1, description="consecutive low-clearance or narrow bins that make a passage")
    passage_width: float = Field(1.4, gt=0, description="a free width below this between obstacles is a passage [m]")
    rise_threshold: float = Field(0.06, gt=0, description="ground rise that is not flat [m]")
    jump_threshold: float = Field(0.05, gt=0, description="a riser event this high is a step edge [m]")
    flat_tolerance: float = Field(0.02, ge=0, description="bin-to-bin rise still counted as flat tread [m]")
    rise_window: float = Field(1.2, gt=0.2, description="length of the rise examined from its foot [m]")
    stairs_flatness: float = Field(
        0.5, gt=0, lt=1, description="below this share of the rise made outside sharp risers, it is stairs"
    )
    riser_length: float = Field(0.3, gt=0, description="longest x extent of one riser event [m] (under a tread)")
    hidden_drops: int = Field(
        0,
        ge=0,
        description="a descent with this many step edges whose foot is hidden from view is stairs, not a "
        "ramp (0: off; for cameras low over small steps, which see a staircase down as a ramp)",
    )
    hidden_drop_range: float = Field(1.5, gt=0, description="how far ahead hidden step edges are looked for [m]")
    max_step: float = Field(0.22, gt=0, description="largest step between passable cells [m]")
    max_roughness: float = Field(0.10, gt=0, description="largest height range within a passable cell [m]")
    max_incline_deg: float = Field(25.0, gt=0, lt=90, description="steepest passable incline [deg]")
    min_headroom: float = Field(0.5, gt=0, description="no overhead within this height above passable ground [m]")
    surface_band: float = Field(
        0.04, gt=0, description="a pixel within this of its cell's ground (or of a step edge's top) is on it [m]"
    )
    seed: int = Field(0, ge=0, description="RANSAC RNG seed (one sequence per perceptor)")


@dataclass(frozen=True)
class FloorPlane:
    """z = a x + b y + c in the heading frame; ``inliers`` share of the points fitted."""

    a: float
    b: float
    c: float
    inliers: float

    def height_of(self, points: np.ndarray) -> np.ndarray:
        """Height of points (..., 3) above the plane, along the plane's normal [m]."""
        n = math.sqrt(self.a**2 + self.b**2 + 1)
        return (points[..., 2] - self.a * points[..., 0] - self.b * points[..., 1] - self.c) / n


class DepthGeometry:
    """The depth-geometry perceptor: ``perceive(reading, camera) -> TerrainEstimate``."""

    def __init__(self, params: DepthGeometryParams | None = None) -> None:
        self.p = params or DepthGeometryParams()
        self._rng = np.random.default_rng(self.p.seed)

    # -- 2. floor ---------------------------------------------------------------------------------
    def fit_floor(self, points: np.ndarray) -> FloorPlane:
        """RANSAC with the tilt and height priors on (k, 3) points; the identity plane if none fits."""
        p = self.p
        near = points[(points[:, 0] > p.near_x[0]) & (points[:, 0] < p.near_x[1])]
        near = near[np.abs(near[:, 2]) < p.max_offset + math.tan(math.radians(p.max_tilt_deg)) * p.near_x[1]]
        if len(near) >= 30:  # the robot stands on the floor: fit the nearest ``floor_depth`` m of it
            closest = float(np.percentile(near[:, 0], 2))
            near = near[near[:, 0] < closest + p.floor_depth]
        if len(near) < 30:
            return FloorPlane(0.0, 0.0, 0.0, 0.0)
        if len(near) > 3000:
            near = near[self._rng.choice(len(near), 3000, replace=False)]
        best, best_count = None, 0
        max_slope = math.tan(math.radians(p.max_tilt_deg))
        design = np.column_stack([near[:, 0], near[:, 1], np.ones(len(near))])
        for _ in range(p.ransac_iterations):
            sample = near[self._rng.choice(len(near), 3, replace=False)]
            try:
                a, b, c = np.linalg.solve(np.column_stack([sample[:, 0], sample[:, 1], np.ones(3)]), sample[:, 2])
            except np.linalg.LinAlgError:
                continue
            if math.hypot(a, b) > max_slope or abs(c) > p.max_offset:
                continue
            count = int((np.abs(design @ np.array([a, b, c]) - near[:, 2]) < p.inlier_band).sum())
            if count > best_count:
                best, best_count = (a, b, c), count
        if best is None:
            return FloorPlane(0.0, 0.0, 0.0, 0.0)
        inliers = np.abs(design @ np.array(best) - near[:, 2]) < p.inlier_band
        # refine the tilt only (z = a x + b y): a mis-tilted mount turns the floor about the camera, so
        # its height under the robot stays ~0, and a free intercept would lean the plane onto a ramp's foot
        a, b = np.linalg.lstsq(design[inliers, :2], near[inliers, 2], rcond=None)[0]
        return FloorPlane(float(a), float(b), 0.0, float(inliers.mean()))

    # -- the whole pipeline -------------------------------------------------------------------------
    def perceive(self, reading: dict[str, np.ndarray], camera: CameraModel) -> TerrainEstimate:
        p = self.p
        depth = reading["depth"]
        points_img = camera.back_project(depth)  # (H, W, 3), NaN where no return
        valid = np.isfinite(points_img[..., 0])
        points = points_img[valid]
        floor = self.fit_floor(points)
        # re-levelled coordinates: height above the floor plane, x and y unchanged (small tilts)
        z = floor.height_of(points)
        x, y = points[:, 0], points[:, 1]
        nx, ny = int(round(p.range_x / p.cell)), int(round(2 * p.half_width / p.cell))
        ix = np.floor(x / p.cell).astype(np.int64)
        iy = np.floor((y + p.half_width) / p.cell).astype(np.int64)
        inside = (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
        cells = ix[inside] * ny + iy[inside]
        zi = z[inside]
        ground = np.full(nx * ny, np.inf)
        np.minimum.at(ground, cells, zi)
        top_ground = np.full(nx * ny, -np.inf)  # highest point within the ground layer band (roughness)
        overhead = np.full(nx * ny, np.inf)
        layer = zi - ground[cells]
        in_band = layer <= p.overhead_gap
        np.maximum.at(top_ground, cells[in_band], zi[in_band])
        np.minimum.at(overhead, cells[~in_band], zi[~in_band])
        # the ground level of a cell: the mean of its lowest band of points (the minimum alone is biased
        # low by depth noise)
        low_band = layer <= p.surface_band
        level_sum = np.bincount(cells[low_band], zi[low_band], minlength=nx * ny)
        level_count = np.bincount(cells[low_band], minlength=nx * ny)
        with np.errstate(invalid="ignore", divide="ignore"):
            level = np.where(level_count > 0, level_sum / level_count, np.inf)
        ground, top_ground, overhead, level = (a.reshape(nx, ny) for a in (ground, top_ground, overhead, level))
        seen = np.isfinite(ground)
        clearance = overhead - np.where(seen, ground, 0.0)
        label, confidence, boundary, slope_deg, step_height, min_clear = self._classify(level, clearance, seen)
        passable_cells = self._passable_cells(ground, top_ground, clearance, seen)
        # pixels on passable ground
        pix_passable = np.zeros(depth.shape, dtype=bool)
        valid_idx = np.flatnonzero(valid.ravel())[inside]
        cell_ok = passable_cells.ravel()[cells]
        top_of_cell = top_ground.ravel()[cells]
        near_ground = (layer <= p.surface_band) | (np.abs(zi - top_of_cell) <= p.surface_band)
        up = _upward_pixels(points_img, p.max_incline_deg + 20.0).ravel()[valid_idx]  # risers are not ground
        pix_passable.ravel()[valid_idx[cell_ok & near_ground & up]] = True
        pix_passable = cv2.morphologyEx(pix_passable.astype(np.uint8), cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8)) > 0
        ground_points = np.column_stack(
            [x[inside][cell_ok & near_ground], y[inside][cell_ok & near_ground], zi[cell_ok & near_ground]]
        )
        cell_level = level.ravel()[cells]  # the cell's ground level: noise-averaged, unlike one pixel's height
        instances = self._surface_instances(
            label, confidence, depth.shape, valid_idx, cell_level, cell_ok, pix_passable
        )
        return TerrainEstimate(
            label=label,
            confidence=confidence,
            slope=math.radians(slope_deg),
            step_height=step_height,
            clearance=min_clear,
            boundary_distance=boundary,
            passable_mask=pix_passable,
            passable_points=ground_points.astype(np.float32),
            instances=instances,
        )

    def _surface_instances(self, label, confidence, shape, valid_idx, cell_level, cell_ok, passable) -> tuple:
        """The walkable surfaces as object masks (the only COCO classes geometry can tell): ``floor`` =
        passable pixels at floor level; ``slope`` / ``steps`` = the reachable raised surface (risers
        included) when the scene is a ramp / stairs. Scores: the class confidence."""
        raised = np.zeros(shape, dtype=bool)
        raised.ravel()[valid_idx[cell_ok & (cell_level > self.p.rise_threshold / 2)]] = True
        kernel = np.ones((5, 5), np.uint8)  # dropouts leave holes; masks are scored up to IoU 0.95
        raised = cv2.morphologyEx(raised.astype(np.uint8), cv2.MORPH_CLOSE, kernel) > 0
        floor = cv2.morphologyEx((passable & ~raised).astype(np.uint8), cv2.MORPH_CLOSE, kernel) > 0
        floor &= ~raised
        out = []
        if floor.sum() >= 20:
            out.append(InstanceMask("floor", 0.9, floor))
        feature = {"slope": "slope", "stairs": "steps"}.get(label)
        if feature is not None and raised.sum() >= 20:
            out.append(InstanceMask(feature, float(confidence), raised))
        return tuple(out)

    # -- 4. the corridor profile and the class --------------------------------------------------------
    def _classify(self, ground: np.ndarray, clearance: np.ndarray, seen: np.ndarray) -> tuple:
        p = self.p
        ny = ground.shape[1]
        half = int(round(p.corridor_half_width / p.cell))
        mid = ny // 2
        band = slice(max(mid - half, 0), min(mid + half, ny))
        g = np.where(seen[:, band], ground[:, band], np.nan)
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # bins with nothing seen give NaN, on purpose
            profile = np.nanmedian(g, axis=1) if np.isfinite(g).any() else np.full(len(g), np.nan)
            clear = np.nanmin(np.where(seen[:, band], clearance[:, band], np.nan), axis=1)
        xs = (np.arange(len(profile)) + 0.5) * p.cell
        raw = profile  # unsmoothed: its unseen bins are the shadows behind step edges
        edges = _running_nanmedian(profile, 3)  # keeps 25-35 cm stair treads' edges for the jump test
        profile = _running_nanmedian(profile, 5)  # 25 cm: depth noise out, for rises and ramp lines
        known = np.isfinite(profile)
        # the ground cannot rise more than a step between bins: higher bins are obstacles (a box, the
        # underside of smoke or a fallen shelf seen with no floor below), not ground
        level = 0.0
        for i in np.flatnonzero(known):
            if profile[i] > level + p.max_step:
                known[i] = False
            else:
                level = max(level, profile[i]) if profile[i] > level else level
        clear = np.where(np.isfinite(clear), clear, np.inf)
        width = self._free_width(clearance, seen)
        low = ((clear < p.passage_clearance) & known) | (width < p.passage_width)
        run = _first_run(low, p.passage_bins)
        if run is not None:
            lows = clear[low & np.isfinite(clear)]
            scale = 0.15 * p.passage_clearance  # 26 cm for a humanoid's 1.75 m, 7 cm for a1's 0.45 m
            margin = float(np.clip((p.passage_clearance - np.median(lows)) / scale, 0, 1)) if len(lows) else 0.5
            return (
                "passage",
                0.5 + 0.5 * margin,
                float(xs[run] - p.cell / 2),
                0.0,
                0.0,
                float(np.min(lows, initial=np.inf)),
            )
        prof = profile[known]
        prof_edges = edges[known]
        px = xs[known]
        if len(prof) < 5:
            return "flat", 0.5, math.inf, 0.0, 0.0, math.inf
        rise = self._rise(px, prof, prof_edges)
        if rise is None:  # going down: the same analysis of the mirrored profile (a descent's risers are hidden)
            rise = self._rise(px, -prof, -prof_edges)
            if rise is not None:
                rise = (rise[0], rise[1], rise[2], -rise[3], rise[4])
                hidden = self._hidden_drops(xs, raw) if rise[0] == "slope" and p.hidden_drops else []
                if (
                    p.hidden_drops and len(hidden) >= p.hidden_drops
                ):  # a ramp down is seen whole this near; a step's riser is not
                    drops = [d for _, d in hidden]
                    rise = ("stairs", min(0.5 + 0.25 * len(hidden), 1.0), hidden[0][0], 0.0, float(np.median(drops)))
        if rise is None:
            margin = float(np.clip(1 - np.nanmax(np.abs(prof)) / p.rise_threshold, 0, 1))
            return "flat", 0.5 + 0.5 * margin, math.inf, 0.0, 0.0, math.inf
        label, confidence, boundary, angle, step_height = rise
        return label, confidence, boundary, angle, step_height, math.inf

    def _rise(self, px: np.ndarray, prof: np.ndarray, prof_edges: np.ndarray) -> tuple | None:
        """(label, confidence, boundary [m], angle [deg], step height [m]) of a rise in the corridor
        profile (x ``px``, ground ``prof``, edge-keeping ``prof_edges``), None when it does not rise."""
        p = self.p
        raised = np.zeros(len(prof), dtype=bool)
        run_start = _first_run(prof > p.rise_threshold, 4)  # a rise persists over 20 cm, noise does not
        if run_start is not None:
            raised[run_start:] = prof[run_start:] > p.rise_threshold
        if not raised.any():
            return None
        first = int(np.argmax(raised))
        # the rising part: from a little before the first raised bin to the top (or 1.6 m on)
        start = max(first - 3, 0)
        stop = min(len(prof), start + int(round(p.rise_window / p.cell)))
        seg_x, seg_z = px[start:stop], prof[start:stop]
        seg_edges = prof_edges[start:stop]
        finite = np.isfinite(seg_edges)
        ex, ez = seg_x[finite], seg_edges[finite]
        # stairs rise in sharp risers between flat treads; a ramp rises all along. Consecutive rising
        # differences are merged into one riser event (a riser seen between two bins splits its jump);
        # ``sharpness`` = share of the total rise made in events no longer than ``riser_length``.
        diffs = np.diff(ez)
        dx = np.diff(ex)
        rising_step = diffs > p.flat_tolerance
        total = float(np.clip(diffs, 0, None).sum()) or 1e-6
        sharp, jumps, k = 0.0, [], 0
        while k < len(diffs):
            if not rising_step[k]:
                k += 1
                continue
            m = k
            while m + 1 < len(diffs) and rising_step[m + 1]:
                m += 1
            rise, length = float(diffs[k : m + 1].sum()), float(dx[k : m + 1].sum())
            if rise > p.jump_threshold and length <= p.riser_length:
                sharp += rise
                jumps.append(rise)
            k = m + 1
        flatness = 1.0 - sharp / total  # ~0 for stairs, ~1 for a ramp
        if flatness < p.stairs_flatness:
            step_height = float(np.median(jumps)) if jumps else 0.0
            confidence = 0.5 + 0.5 * float(np.clip((p.stairs_flatness - flatness) / 0.3, 0, 1))
            boundary = float(px[first] - p.cell / 2)
            return "stairs", confidence, boundary, 0.0, step_height
        # slope: a line through the rising bins (those above the floor), its zero crossing
        # fit the incline only: from the floor to where the profile first reaches 90 % of its top (the
        # plateau after it would flatten the line)
        top = int(np.argmax(seg_z >= 0.9 * np.nanmax(seg_z)))
        rising = (seg_z > p.rise_threshold / 2) & (np.arange(len(seg_z)) <= top)
        if rising.sum() >= 3:
            k, b = np.polyfit(seg_x[rising], seg_z[rising], 1)
        else:
            k, b = np.polyfit(seg_x, seg_z, 1)
        angle = math.degrees(math.atan(max(k, 0.0)))
        boundary = float(-b / k) if k > 1e-3 else float(px[first])
        confidence = 0.5 + 0.5 * float(np.clip((flatness - p.stairs_flatness) / 0.4, 0, 1))
        return "slope", confidence, boundary, angle, 0.0

    def _hidden_drops(self, xs: np.ndarray, raw: np.ndarray) -> list[tuple[float, float]]:
        """(x [m], drop [m]) of step edges going down: a seen bin, then bins not seen (the floor in the
        edge's shadow, out of the camera's sight), then ground lower by more than ``jump_threshold``,
        within ``hidden_drop_range`` m. A ramp down that near is seen whole: its profile has no such gaps."""
        p = self.p
        seen = np.flatnonzero(np.isfinite(raw) & (xs <= p.hidden_drop_range))
        out = []
        for i, j in zip(seen[:-1], seen[1:], strict=True):
            if j - i >= 2 and raw[i] - raw[j] > p.jump_threshold:
                out.append((float(xs[i] + p.cell / 2), float(raw[i] - raw[j])))
        return out

    def _free_width(self, clearance: np.ndarray, seen: np.ndarray) -> np.ndarray:
        """(nx,) free width [m] around the heading axis per x bin: the run of cells about y = 0 without
        an obstacle under ``passage_clearance`` (inf where the bin is not seen across the corridor)."""
        p = self.p
        nx, ny = clearance.shape
        mid = ny // 2
        blocked = seen & (clearance < p.passage_clearance)
        width = np.full(nx, np.inf)
        reach = int(round(1.5 / p.cell))  # look 1.5 m to each side
        for i in range(nx):
            if not seen[i, mid - 2 : mid + 2].any():
                continue
            left = np.flatnonzero(blocked[i, mid : mid + reach])
            right = np.flatnonzero(blocked[i, max(mid - reach, 0) : mid][::-1])
            if len(left) and len(right):
                width[i] = (left[0] + right[0]) * p.cell
        return width

    # -- 5. the passable cells ---------------------------------------------------------------------------
    def _passable_cells(
        self, ground: np.ndarray, top_ground: np.ndarray, clearance: np.ndarray, seen: np.ndarray
    ) -> np.ndarray:
        """(nx, ny) bool: cells reachable from the first metre ahead through neighbour steps of at most
        ``max_step`` under ``min_headroom`` of free height, whose own surface is smooth and not steep."""
        p = self.p
        g = np.where(seen, ground, np.nan)
        step = np.zeros_like(g)
        incline = np.zeros_like(g)
        for axis in (0, 1):
            ahead, behind = np.roll(g, -1, axis), np.roll(g, 1, axis)
            for neighbour in (ahead, behind):
                d = np.abs(neighbour - g)
                step = np.fmax(step, np.where(np.isfinite(d), d, 0.0))
            central = np.abs(ahead - behind) / (2 * p.cell)
            incline = np.fmax(incline, np.where(np.isfinite(central), central, 0.0))
        connect = (seen & (step <= p.max_step) & (clearance > p.min_headroom)).astype(np.uint8)
        # far cells hold few points and leave unseen gaps: close one-cell holes before connecting
        connect = cv2.morphologyEx(connect, cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8)) & (step <= p.max_step)
        _, components = cv2.connectedComponents(connect, connectivity=4)
        # start: the nearest half metre of seen ground in front of the robot (the view may begin 1.5 m out)
        rows = np.flatnonzero(seen[:, ground.shape[1] // 2 - 6 : ground.shape[1] // 2 + 6].any(axis=1))
        first = int(rows[0]) if len(rows) else 0
        start = components[first : first + max(int(round(0.5 / p.cell)), 1), :]
        reachable = np.isin(components, np.unique(start[start > 0]))
        smooth = (top_ground - ground < p.max_roughness) & (incline < math.tan(math.radians(p.max_incline_deg)))
        # a stair's edge cells are rough (both levels in one cell) but walked over: keep cells whose
        # rough part is a single step of at most max_step between two smooth neighbours
        edge = reachable & ~smooth & (top_ground - ground <= p.max_step)
        ok = (reachable & (smooth | edge)).astype(np.uint8)
        # specks: components of fewer than min_cells cells (an opening would also eat the map's first row)
        count, parts, stats, _ = cv2.connectedComponentsWithStats(ok, connectivity=4)
        small = np.flatnonzero(stats[:, cv2.CC_STAT_AREA] < 4)
        return (ok > 0) & ~np.isin(parts, small[small > 0])


def _upward_pixels(points: np.ndarray, max_tilt_deg: float) -> np.ndarray:
    """(H, W) bool: pixels whose surface normal, from 5 x 5 box-averaged points (noise averaged out,
    dropouts skipped), lies within ``max_tilt_deg`` of vertical (NaN-free smoothing, then
    ``camera_model.upward_facing``)."""
    valid = np.isfinite(points[..., 0]).astype(np.float32)
    filled = np.nan_to_num(points, nan=0.0).astype(np.float32)
    weight = cv2.blur(valid, (5, 5))
    smooth = (
        np.stack([cv2.blur(filled[..., k], (5, 5)) for k in range(3)], axis=-1) / np.maximum(weight, 1e-6)[..., None]
    )
    return upward_facing(smooth, max_tilt_deg, unknown=True)


def _running_nanmedian(values: np.ndarray, window: int) -> np.ndarray:
    """Median over a centred window, ignoring NaN; NaN where the window holds none or the value is NaN."""
    half = window // 2
    padded = np.pad(values, half, constant_values=np.nan)
    windows = np.lib.stride_tricks.sliding_window_view(padded, window)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        out = np.nanmedian(windows, axis=1)
    return np.where(np.isfinite(values), out, np.nan)


def _first_run(mask: np.ndarray, length: int) -> int | None:
    """Index where ``mask`` first holds ``length`` True values in a row, or None."""
    count = 0
    for i, value in enumerate(mask):
        count = count + 1 if value else 0
        if count >= length:
            return i - length + 1
    return None
