"""Ground plane estimate from where the feet last touched down.

Each foot keeps its most recent contact position; a plane ``z = a + b x + c y`` is fitted to them by
least squares (four points for a quadruped), so the body height reference and the swing footholds
follow slopes and steps without knowledge of the terrain model.
"""

from __future__ import annotations

import numpy as np


class GroundPlane:
    def __init__(self, foot_pos: np.ndarray, site_above_ground: float) -> None:
        """``foot_pos`` (n, 3) [m] of the feet standing on the ground; the foot sites sit
        ``site_above_ground`` [m] above the surface (the foot radius for sphere feet)."""
        self.contact_pos = foot_pos.copy()
        self.site_above_ground = site_above_ground
        self.coef = np.array([float(foot_pos[:, 2].mean() - site_above_ground), 0.0, 0.0])

    def update(self, foot_pos: np.ndarray, contact: np.ndarray) -> None:
        self.contact_pos[contact] = foot_pos[contact]
        pts = self.contact_pos
        design = np.column_stack([np.ones(len(pts)), pts[:, 0], pts[:, 1]])  # (n, 3)
        coef, *_ = np.linalg.lstsq(design, pts[:, 2] - self.site_above_ground, rcond=None)
        self.coef = coef

    def height(self, x: float, y: float) -> float:
        """Surface height [m] at (x, y)."""
        return float(self.coef[0] + self.coef[1] * x + self.coef[2] * y)

    def heights(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Surface heights [m] at points (x, y), arrays of one shape."""
        return self.coef[0] + self.coef[1] * x + self.coef[2] * y
