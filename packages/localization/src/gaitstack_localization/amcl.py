"""``amcl``: Monte Carlo localisation on an occupancy grid, the algorithms of ROS AMCL, vectorised.

After Thrun, Burgard and Fox, *Probabilistic Robotics* (2005), as ROS AMCL implements them; the
parameters are named as nav2's ``amcl`` names them, with its defaults.

- Motion: ``sample_motion_model_odometry`` (table 5.6). An odometry step (x, y, theta) -> (x', y',
  theta') is read as ``d_rot1 = atan2(dy, dx) - theta``, ``d_trans = hypot(dx, dy)``, ``d_rot2 = dtheta
  - d_rot1``; each particle draws ``rot1 ~ N(d_rot1, alpha1 d_rot1^2 + alpha2 d_trans^2)``, ``trans ~
  N(d_trans, alpha3 d_trans^2 + alpha4 (d_rot1^2 + d_rot2^2))``, ``rot2 ~ N(d_rot2, alpha1 d_rot2^2 +
  alpha2 d_trans^2)`` (variances), as AMCL does, with the rotations taken the short way round.
- Measurement: the likelihood field (table 6.3): for each of ``max_beams`` beams spread over the scan,
  the end point in the map, its distance d to the nearest occupied cell (precomputed, capped at
  ``laser_likelihood_max_dist``), ``pz = z_hit exp(-d^2 / (2 sigma_hit^2)) + z_rand / range_max``, and
  AMCL's combination ``p = 1 + sum(pz^3)`` per particle (its ad-hoc cube that keeps many beams from
  over-sharpening the weights). Beams without a return are skipped.
- Updates only after the odometry moved ``update_min_d`` [m] or ``update_min_a`` [rad].
- Resampling: low-variance (table 4.4) every ``resample_interval`` updates, the particle count chosen by
  KLD sampling (Fox 2003) on a 0.5 m x 0.5 m x 10 deg histogram: ``n = (k - 1) / (2 pf_err) (1 - 2 /
  (9 (k - 1)) + sqrt(2 / (9 (k - 1))) z)^3`` with z the upper ``pf_z`` quantile, clipped to
  [``min_particles``, ``max_particles``]; with ``recovery_alpha_slow`` / ``recovery_alpha_fast`` > 0 a
  share ``max(0, 1 - w_fast / w_slow)`` of particles is drawn uniformly over the free space
  (kidnapped-robot recovery).
- Estimate: the weighted mean position and circular mean heading around the heaviest histogram bin (a
  flat-window mean shift: the heaviest mode's mean, where AMCL reports its best cluster).
- Global start (no initial pose): uniform over the free cells and headings, as AMCL's
  ``global_localization``; or, with ``global_search`` (not in AMCL), a correlative search on the first
  scan: every pose of a grid (``global_search_step``, ``global_search_yaw_deg``) over the free space
  scored by the same likelihood, the particles started on the ``global_search_keep`` best with weights
  ``(score / best)^global_search_power`` (the cube-sum is too flat to tell the best poses apart).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from statistics import NormalDist

import numpy as np
from gaitstack import GaitstackError, Params
from pydantic import Field, model_validator

ESTIMATE_RADIUS_M = 1.0  # [m] window of the estimate's mean shift
ESTIMATE_RADIUS_YAW = math.radians(30.0)  # [rad]


class AMCLParams(Params):
    min_particles: int = Field(500, ge=1, description="fewest particles (KLD lower bound)")
    max_particles: int = Field(2000, ge=1, description="most particles (KLD upper bound)")
    alpha1: float = Field(0.2, ge=0, description="rotation noise from rotation [-]")
    alpha2: float = Field(0.2, ge=0, description="rotation noise from translation [rad^2/m^2]")
    alpha3: float = Field(0.2, ge=0, description="translation noise from translation [-]")
    alpha4: float = Field(0.2, ge=0, description="translation noise from rotation [m^2/rad^2]")
    laser_likelihood_max_dist: float = Field(2.0, gt=0, description="distance-field cap [m]")
    laser_max_range: float = Field(100.0, gt=0, description="beams beyond this are ignored [m]")
    max_beams: int = Field(60, ge=1, description="beams used per update, spread over the scan")
    sigma_hit: float = Field(0.2, gt=0, description="measurement noise [m]")
    z_hit: float = Field(0.5, ge=0, le=1, description="weight of the hit model [-]")
    z_rand: float = Field(0.5, ge=0, le=1, description="weight of the random-measurement model [-]")
    pf_err: float = Field(0.05, gt=0, lt=1, description="KLD error bound [-]")
    pf_z: float = Field(0.99, gt=0.5, lt=1, description="KLD confidence [-]")
    recovery_alpha_fast: float = Field(0.0, ge=0, le=1, description="fast average of the weights (0: no recovery)")
    recovery_alpha_slow: float = Field(0.0, ge=0, le=1, description="slow average of the weights (0: no recovery)")
    resample_interval: int = Field(1, ge=1, description="updates between resamplings")
    update_min_d: float = Field(0.25, ge=0, description="travel before an update [m]")
    update_min_a: float = Field(0.2, ge=0, description="rotation before an update [rad]")
    initial_pose: tuple[float, float, float] | None = Field(None, description="(x, y, yaw) start; None: global")
    initial_cov: tuple[float, float, float] = Field(
        (0.25, 0.25, 0.0685), description="start variances x, y [m^2], yaw [rad^2]"
    )
    seed: int = Field(0, ge=0, description="RNG seed of the filter")
    global_search: bool = Field(
        False,
        description="global localisation: score every pose of a grid over the free space on the first "
        "scan (correlative search) and start the particles on the best, instead of uniformly",
    )
    global_search_step: float = Field(0.2, gt=0, description="position spacing of the search grid [m]")
    global_search_yaw_deg: float = Field(10.0, gt=0, le=90, description="heading spacing of the search grid [deg]")
    global_search_keep: int = Field(300, ge=1, description="best poses of the search the particles start on")
    global_search_power: float = Field(20.0, ge=0, description="sharpening of the best poses' weights [-]")

    @model_validator(mode="after")
    def _bounds(self) -> AMCLParams:
        if self.min_particles > self.max_particles:
            raise ValueError(
                f"min_particles ({self.min_particles}) must not exceed max_particles ({self.max_particles})"
            )
        return self


@dataclass(frozen=True)
class LikelihoodField:
    """Distance [m] from each cell centre to the nearest occupied one, capped; the grid's geometry."""

    distance: np.ndarray  # (rows, cols), row 0 at y = origin
    resolution: float
    origin: tuple[float, float]
    free: np.ndarray  # (k, 2) world (x, y) of free cells, for uniform draws
    _tables: dict = field(default_factory=dict, compare=False, repr=False)

    @classmethod
    def from_occupancy(cls, occupied: np.ndarray, free: np.ndarray, resolution: float, origin, max_dist: float):
        from scipy.ndimage import distance_transform_edt

        if not occupied.any():
            distance = np.full(occupied.shape, max_dist)
        else:
            distance = np.minimum(distance_transform_edt(~occupied) * resolution, max_dist)
        rows, cols = np.nonzero(free)
        centres = np.column_stack([origin[0] + (cols + 0.5) * resolution, origin[1] + (rows + 0.5) * resolution])
        return cls(distance, resolution, (float(origin[0]), float(origin[1])), centres)

    def pz_cubed(self, sigma: float, z_hit: float, z_rand: float, range_max: float, max_dist: float) -> np.ndarray:
        """((rows + 2) * (cols + 2),) float32 ``pz^3`` per cell of the grid padded by one cell on every
        side (the padding: outside the map, at ``max_dist``), cached for the last parameters."""
        key = (sigma, z_hit, z_rand, range_max, max_dist)
        cached = self._tables.get(key)
        if cached is None:
            rows, cols = self.distance.shape
            d = np.full((rows + 2, cols + 2), max_dist)
            d[1:-1, 1:-1] = self.distance
            pz = z_hit * np.exp(-(d**2) / (2 * sigma**2)) + z_rand / range_max
            cached = self._tables[key] = (pz**3).astype(np.float32).ravel()
        return cached

    def pz_cubed_u16(self, sigma: float, z_hit: float, z_rand: float, range_max: float, max_dist: float):
        """``pz_cubed`` quantised to uint16 (half the bytes, so more of the gather, most of an update,
        stays in cache) and the scale that turns a sum of its entries back into pz^3: (table, scale).
        Each entry is off by at most scale / 2 = 7.6e-6 of the largest pz^3."""
        key = ("u16", sigma, z_hit, z_rand, range_max, max_dist)
        if key not in self._tables:
            table = self.pz_cubed(sigma, z_hit, z_rand, range_max, max_dist)
            scale = float(table.max()) / 65535.0 or 1.0
            self._tables[key] = (np.round(table / scale).astype(np.uint16), scale)
        return self._tables[key]


def sample_motion_odometry(
    particles: np.ndarray, before: np.ndarray, after: np.ndarray, alphas: tuple[float, float, float, float], rng
) -> np.ndarray:
    """Particles (n, 3) moved by the odometry step ``before -> after`` (3,) with noise (table 5.6)."""
    a1, a2, a3, a4 = alphas
    dx, dy = after[0] - before[0], after[1] - before[1]
    trans = math.hypot(dx, dy)
    rot1 = _wrap(math.atan2(dy, dx) - before[2]) if trans > 0.01 else 0.0
    rot2 = _wrap(after[2] - before[2] - rot1)
    # AMCL: take the rotations the short way (a step backwards is not a half turn)
    rot1_noise = min(abs(_wrap(rot1)), abs(_wrap(rot1 - math.pi)))
    rot2_noise = min(abs(_wrap(rot2)), abs(_wrap(rot2 - math.pi)))
    n = len(particles)
    r1 = rot1 - rng.normal(0, math.sqrt(a1 * rot1_noise**2 + a2 * trans**2), n)
    t = trans - rng.normal(0, math.sqrt(a3 * trans**2 + a4 * (rot1_noise**2 + rot2_noise**2)), n)
    r2 = rot2 - rng.normal(0, math.sqrt(a1 * rot2_noise**2 + a2 * trans**2), n)
    out = particles.copy()
    out[:, 0] += t * np.cos(out[:, 2] + r1)
    out[:, 1] += t * np.sin(out[:, 2] + r1)
    out[:, 2] = _wrap(out[:, 2] + r1 + r2)
    return out


def likelihood_field_weights(
    particles: np.ndarray,
    ranges: np.ndarray,
    angles: np.ndarray,
    field: LikelihoodField,
    p: AMCLParams,
    range_max: float,
) -> np.ndarray:
    """AMCL's likelihood-field factor ``1 + sum(pz^3)`` (n,) of a scan for every particle (n, 3).

    Vectorised for speed (the filter's innermost loop, particles x beams): the end points of all
    beams from all particles, in cells of the padded grid, are two float32 matrix products,
    ``[u, v] = [x / res + 1, cos, -sin] @ [1; bx; by]`` and ``[y / res + 1, sin, cos] @ [...]`` with
    (bx, by) the beam's end in the robot frame [cells]; clipped into the padding (off the map reads
    the capped distance), truncated to cell indices (non-negative, so truncation is floor), and one
    gather from ``pz^3`` tabulated per cell once for the parameters, quantised to uint16 (each beam's
    term within 7.6e-6 of the largest pz^3; half the table's bytes made the update 20 % faster).
    """
    valid = np.isfinite(ranges) & (ranges < min(p.laser_max_range, range_max))
    idx = np.flatnonzero(valid)
    if len(idx) == 0:
        return np.ones(len(particles))
    step = max(len(idx) // p.max_beams, 1)
    idx = idx[::step][: p.max_beams]
    r, a = ranges[idx].astype(np.float64), angles[idx].astype(np.float64)
    inv = 1.0 / field.resolution
    beams = np.empty((3, len(idx)), np.float32)
    beams[0], beams[1], beams[2] = 1.0, r * np.cos(a) * inv, r * np.sin(a) * inv
    n = len(particles)
    c, s = np.cos(particles[:, 2]), np.sin(particles[:, 2])
    along_u = np.empty((n, 3), np.float32)
    along_u[:, 0], along_u[:, 1], along_u[:, 2] = (particles[:, 0] - field.origin[0]) * inv + 1.0, c, -s
    along_v = np.empty((n, 3), np.float32)
    along_v[:, 0], along_v[:, 1], along_v[:, 2] = (particles[:, 1] - field.origin[1]) * inv + 1.0, s, c
    rows, cols = field.distance.shape
    u = along_u @ beams  # (n, m) columns of the padded grid
    np.clip(u, 0.0, cols + 1.0, out=u)  # in place: these arrays are megabytes, each copy costs
    v = along_v @ beams
    np.clip(v, 0.0, rows + 1.0, out=v)
    flat = v.astype(np.int32)
    flat *= cols + 2
    flat += u.astype(np.int32)
    table, scale = field.pz_cubed_u16(p.sigma_hit, p.z_hit, p.z_rand, range_max, p.laser_likelihood_max_dist)
    return 1.0 + table.take(flat).sum(axis=1, dtype=np.uint32) * scale  # an exact integer sum, then scaled


def kld_particle_count(k_bins: int, p: AMCLParams) -> int:
    """KLD-sampling's particle count for ``k_bins`` occupied histogram bins, clipped to the bounds."""
    if k_bins <= 1:
        return p.min_particles
    z = NormalDist().inv_cdf(p.pf_z)  # the standard normal quantile (stdlib: scipy.stats costs 3 s of CLI start-up)
    k = k_bins - 1
    b = 2.0 / (9.0 * k)
    n = math.ceil(k / (2 * p.pf_err) * (1 - b + math.sqrt(b) * z) ** 3)
    return int(min(max(n, p.min_particles), p.max_particles))


def low_variance_resample(weights: np.ndarray, count: int, rng) -> np.ndarray:
    """Indices (count,) drawn by one random offset and equal steps through the cumulative weights."""
    cumulative = np.cumsum(weights / weights.sum())
    cumulative[-1] = 1.0
    u = (rng.random() + np.arange(count)) / count
    return np.searchsorted(cumulative, u, side="right").clip(0, len(weights) - 1)


class AMCL:
    """The filter: ``reset(field)``, ``update(odometry_pose, ranges, angles, range_max)``, ``estimate()``."""

    def __init__(self, params: AMCLParams | None = None) -> None:
        self.p = params or AMCLParams()
        self.rng = np.random.default_rng(self.p.seed)
        self.field: LikelihoodField | None = None

    def reset(self, field: LikelihoodField, pose: tuple[float, float, float] | None = None) -> None:
        self.field = field
        pose = pose if pose is not None else self.p.initial_pose
        n = self.p.max_particles
        if pose is None:  # global localisation: uniform over the free cells and headings
            if len(field.free) == 0:
                raise GaitstackError("the map has no free cell to spread particles over", where="localizer")
            cells = field.free[self.rng.integers(len(field.free), size=n)]
            jitter = self.rng.uniform(-0.5, 0.5, size=(n, 2)) * field.resolution
            self.particles = np.column_stack([cells + jitter, self.rng.uniform(-math.pi, math.pi, n)])
        else:
            cov = np.sqrt(np.asarray(self.p.initial_cov))
            self.particles = np.asarray(pose, float) + self.rng.standard_normal((n, 3)) * cov
            self.particles[:, 2] = _wrap(self.particles[:, 2])
        self._global = pose is None
        self.weights = np.full(n, 1.0 / n)
        self._last_odom: np.ndarray | None = None
        self._updates = 0
        self._w_slow = self._w_fast = 0.0

    def update(self, odometry: np.ndarray, ranges: np.ndarray, angles: np.ndarray, range_max: float) -> bool:
        """Fold in one odometry pose and scan; returns whether the filter updated (enough motion)."""
        if self.field is None:
            raise GaitstackError("reset() the localiser with a map first", where="localizer")
        odometry = np.asarray(odometry, float)
        if self._last_odom is None:
            self._last_odom = odometry
            if self._global and self.p.global_search:
                self._search(ranges, angles, range_max)
            return False
        moved = math.hypot(*(odometry[:2] - self._last_odom[:2]))
        turned = abs(_wrap(odometry[2] - self._last_odom[2]))
        if moved < self.p.update_min_d and turned < self.p.update_min_a:
            return False
        p = self.p
        self.particles = sample_motion_odometry(
            self.particles, self._last_odom, odometry, (p.alpha1, p.alpha2, p.alpha3, p.alpha4), self.rng
        )
        self._last_odom = odometry
        likelihood = likelihood_field_weights(self.particles, ranges, angles, self.field, p, range_max)
        self.weights = self.weights * likelihood
        total = self.weights.sum()
        w_avg = total / len(self.weights)
        self.weights = self.weights / total if total > 0 else np.full(len(self.weights), 1.0 / len(self.weights))
        if p.recovery_alpha_slow > 0 and p.recovery_alpha_fast > 0:
            self._w_slow = w_avg if self._w_slow == 0 else self._w_slow + p.recovery_alpha_slow * (w_avg - self._w_slow)
            self._w_fast = w_avg if self._w_fast == 0 else self._w_fast + p.recovery_alpha_fast * (w_avg - self._w_fast)
        self._updates += 1
        if self._updates % p.resample_interval == 0:
            self._resample()
        return True

    def _search(self, ranges: np.ndarray, angles: np.ndarray, range_max: float) -> None:
        """Correlative global search on one scan: every free pose of a grid (``global_search_step``,
        ``global_search_yaw_deg``) scored by the likelihood field, in chunks; the particles start on the
        ``global_search_keep`` best, drawn in proportion to their likelihood, jittered within a grid cell.
        Brute force is the method here (as in cartographer's and hector's global matchers): the field
        lookup is vectorised, and it runs once."""
        p, field = self.p, self.field
        assert field is not None
        spacing = max(int(round(p.global_search_step / field.resolution)), 1)
        cells = np.floor((field.free - np.asarray(field.origin)) / field.resolution).astype(np.int64)
        keep = (cells[:, 0] % spacing == 0) & (cells[:, 1] % spacing == 0)
        positions = field.free[keep]
        yaws = np.arange(-math.pi, math.pi, math.radians(p.global_search_yaw_deg))
        poses = np.column_stack([np.repeat(positions, len(yaws), axis=0), np.tile(yaws, len(positions))])
        scores = np.concatenate(
            [
                likelihood_field_weights(chunk, ranges, angles, field, p, range_max)
                for chunk in np.array_split(poses, max(len(poses) // 20000, 1))
            ]
        )
        best = np.argsort(scores)[-p.global_search_keep :]
        # AMCL's factor 1 + sum(pz^3) is flat across poses (the random-measurement floor in every beam);
        # the best ones are told apart by a sharpened weight, (score / best score)^global_search_power
        weights = (scores[best] / scores[best].max()) ** p.global_search_power
        weights /= weights.sum()
        n = p.max_particles
        pick = best[self.rng.choice(len(best), size=n, p=weights)]
        jitter = self.rng.uniform(-0.5, 0.5, size=(n, 3)) * [
            p.global_search_step,
            p.global_search_step,
            math.radians(p.global_search_yaw_deg),
        ]
        self.particles = poses[pick] + jitter
        self.particles[:, 2] = _wrap(self.particles[:, 2])
        self.weights = np.full(n, 1.0 / n)

    def _resample(self) -> None:
        p = self.p
        k = len(np.unique(histogram_bins(self.particles)))
        count = kld_particle_count(k, p)
        idx = low_variance_resample(self.weights, count, self.rng)
        particles = self.particles[idx]
        if self._w_slow > 0 and self.field is not None and len(self.field.free):
            inject = self.rng.random(count) < max(0.0, 1.0 - self._w_fast / self._w_slow)
            m = int(inject.sum())
            if m:
                cells = self.field.free[self.rng.integers(len(self.field.free), size=m)]
                particles[inject] = np.column_stack([cells, self.rng.uniform(-math.pi, math.pi, m)])
        self.particles = particles
        self.weights = np.full(count, 1.0 / count)

    def estimate(self) -> np.ndarray:
        """(x, y, yaw) of the belief's heaviest concentration: the KLD histogram's 0.5 m x 0.5 m x 10 deg
        bin of the largest total weight, then twice the weighted mean (position, circular heading) of
        the particles within ``ESTIMATE_RADIUS_M`` and ``ESTIMATE_RADIUS_YAW`` of the last one (a
        mean shift with a flat window). While the belief is one cloud this is the cloud's mean; while
        it has several modes (after a global start, a kidnap) it is the heaviest mode's, where the mean
        over all particles lies between them, and AMCL's own best cluster (touching bins) can span a
        map the particles cover densely."""
        w = self.weights / self.weights.sum()
        pts = self.particles
        _, key = np.unique(histogram_bins(pts), return_inverse=True)
        heaviest = np.argmax(np.bincount(key, weights=w))
        centre = _weighted_pose(pts[key == heaviest], w[key == heaviest])
        for _ in range(2):
            near = (np.hypot(pts[:, 0] - centre[0], pts[:, 1] - centre[1]) < ESTIMATE_RADIUS_M) & (
                np.abs(_wrap(pts[:, 2] - centre[2])) < ESTIMATE_RADIUS_YAW
            )
            centre = _weighted_pose(pts[near], w[near])
        return centre


def histogram_bins(particles: np.ndarray) -> np.ndarray:
    """(n,) int64 key of each particle's bin of the KLD histogram, 0.5 m x 0.5 m x 10 deg (x, y and
    heading packed in 21 bits each); KLD sampling counts the distinct keys, the estimate weighs them."""
    bx = np.floor(particles[:, 0] / 0.5).astype(np.int64)
    by = np.floor(particles[:, 1] / 0.5).astype(np.int64)
    bt = np.floor(particles[:, 2] / math.radians(10)).astype(np.int64)
    return (bx << 42) + (by << 21) + bt


def _weighted_pose(points: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Weighted mean position and circular mean heading of poses (n, 3)."""
    wm = weights / weights.sum()
    yaw = math.atan2(float(wm @ np.sin(points[:, 2])), float(wm @ np.cos(points[:, 2])))
    return np.array([float(wm @ points[:, 0]), float(wm @ points[:, 1]), yaw])


def _wrap(angle):
    return (
        (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi
        if isinstance(angle, np.ndarray)
        else (angle + math.pi) % (2 * math.pi) - math.pi
    )
