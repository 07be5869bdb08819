"""The corners of each foot's collision box in its sole frame, read from the robot's MJCF.

A flat foot of half-extents (a, b, c) whose sole site sits at the bottom face's centre has corners
``(+-a, +-b, 0)`` in the site frame; in general each of the box's 8 corners is

    p_site = R_site^T (p_geom + R_geom (+-a, +-b, +-c) - p_site)   [m], (8, 3)

with poses relative to the body that holds both (MuJoCo's ``geom_pos``/``site_pos``). The IK keeps
these points above the floor (a toe or heel that dips under it is what the ankle keypoint alone
cannot see), and the pipeline measures penetration and hovering on them.
"""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
from gaitstack import GaitstackError, RobotDescription


def sole_corners(robot: RobotDescription, soles: list[str]) -> dict[str, np.ndarray]:
    """{sole site name: (8, 3) corners [m] of the foot box in that site's frame}, for the robot's
    feet (robot.toml [feet]: a site and its box geom). Raises for a sole that is not a foot site or
    whose geom is not a box."""
    model = mujoco.MjModel.from_xml_path(str(robot.mjcf_path))
    feet = {f.site: f.geom for f in robot.config.feet.values()}
    out: dict[str, np.ndarray] = {}
    for site in soles:
        if site not in feet:
            raise GaitstackError(
                f"sole '{site}' is not a foot site of robot '{robot.name}'",
                where="retarget mapping [scale].soles",
                choices=sorted(feet),
                got=site,
                fix="name the sites of robot.toml's [feet] entries",
            )
        s = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site)
        g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, feet[site])
        if g < 0 or model.geom_type[g] != mujoco.mjtGeom.mjGEOM_BOX:
            raise GaitstackError(
                f"foot geom '{feet[site]}' of robot '{robot.name}' is not a box",
                where="robot.toml [feet]",
                fix="retargeting keeps a foot box's corners above the floor; give the foot a box geom",
            )
        if model.geom_bodyid[g] != model.site_bodyid[s]:
            raise GaitstackError(
                f"foot site '{site}' and geom '{feet[site]}' are on different bodies",
                where="robot.toml [feet]",
                fix="put the sole site on the body that holds the foot box",
            )
        r_site = _rotation(model.site_quat[s])
        r_geom = _rotation(model.geom_quat[g])
        half = model.geom_size[g]
        signs = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))  # (8, 3)
        corners_body = model.geom_pos[g] + (signs * half) @ r_geom.T
        out[site] = (corners_body - model.site_pos[s]) @ r_site  # R_site^T (p - p_site), row-wise
    return out


def _rotation(wxyz: np.ndarray) -> np.ndarray:
    mat = np.empty(9)
    mujoco.mju_quat2Mat(mat, np.asarray(wxyz, float))
    return mat.reshape(3, 3)
