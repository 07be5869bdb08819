"""A retargeted reference motion, made cyclic and resampled once on the control grid.

Input: a ``gaitstack-reference/1`` ``.npz`` as ``gaitstack retarget`` writes it (documented in
gaitstack-retarget's ``reference_file.py``; read here from its arrays, so this package does not
depend on the retargeter). The clip is treated as one gait cycle of period
``P = (T - 1) / fps`` [s] whose last frame should repeat the first. Retargeted clips do not close
exactly (IK branches, cropped ends: up to 0.5 rad on a shoulder), so the seam error
``delta = q[T-1] - q[0]`` is spread over the cycle:

    q_cyc[k] = q[k] - delta * k / (T - 1)          (T, n)

which makes ``q_cyc`` periodic and changes no joint's velocity by more than ``|delta| / P``.

Resampling: K = round(P / control_dt) samples at t_k = k control_dt by linear interpolation (the
environment then indexes arrays instead of interpolating per step: 1.7x env throughput in the
prototype, shared/notes/humanoid.md). Velocities are central differences on the cyclic grid.

Contacts are recomputed on the robot, not taken from the source clip's flags (those are empty for
the run clip): forward kinematics of the robot at each sample, a foot is in contact when its sole
site is within ``contact_height`` of the lowest the site gets over the cycle. References derived on
an incline (``gaitstack retarget --slope``) carry ``root_ground``, the ground height under the
pelvis: their pelvis height is taken relative to it, and their contacts are the retargeter's stance
flags (feet at different heights on the incline defeat the lowest-point rule).

Arrays (K samples, n joints in robot.toml order, f feet):

=====================  ========  ==================================================
``q``                  (K, n)    joint positions [rad]
``qd``                 (K, n)    joint velocities [rad/s]
``root_height``        (K,)      pelvis height above the floor [m]
``root_quat``          (K, 4)    pelvis orientation (w, x, y, z) with the cycle's mean heading removed
``root_lin_vel``       (K, 3)    pelvis velocity in the reference's heading frame [m/s]
``root_ang_vel``       (K, 3)    pelvis angular velocity, body frame [rad/s]
``foot_contact``       (K, f)    bool
=====================  ========  ==================================================
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import mujoco
import numpy as np
from gaitstack import GaitstackError

FORMAT = "gaitstack-reference/1"


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of (..., 4) quaternions (w, x, y, z)."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        -1,
    )


def _quat_conj(a: np.ndarray) -> np.ndarray:
    return a * np.array([1.0, -1.0, -1.0, -1.0])


def _slerp_grid(quat: np.ndarray, t_src: np.ndarray, t_dst: np.ndarray) -> np.ndarray:
    """Normalised linear interpolation (nlerp, sign-aligned) of (T, 4) quaternions at t_dst: close to
    slerp for the small per-frame rotations of a 30 Hz clip."""
    q = quat.copy()
    for k in range(1, len(q)):
        if np.dot(q[k], q[k - 1]) < 0:
            q[k] = -q[k]
    out = np.stack([np.interp(t_dst, t_src, q[:, i]) for i in range(4)], -1)
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def _yaw_quat(yaw: np.ndarray | float) -> np.ndarray:
    yaw = np.asarray(yaw, float)
    return np.stack([np.cos(yaw / 2), np.zeros_like(yaw), np.zeros_like(yaw), np.sin(yaw / 2)], -1)


@dataclass(frozen=True)
class ReferenceMotion:
    """One gait cycle of a reference on the control grid (see the module docstring)."""

    path: str
    robot: str
    control_dt: float  # [s]
    period_s: float  # [s]
    speed: float  # mean forward speed of the clip's pelvis [m/s]
    q: np.ndarray
    qd: np.ndarray
    root_height: np.ndarray
    root_quat: np.ndarray
    root_lin_vel: np.ndarray
    root_ang_vel: np.ndarray
    foot_contact: np.ndarray
    seam_error: float  # max |delta| spread over the cycle [rad]

    @property
    def samples(self) -> int:
        return len(self.q)

    def blended(self, other: ReferenceMotion, w: float, where: str = "env.imitation.blend_from") -> ReferenceMotion:
        """The cycle ``(1 - w) self + w other`` (w in [0, 1]): joints, pelvis height, velocities and period
        linearly, the pelvis orientation by nlerp, contacts from the nearer one; the reference a curriculum
        moves along from ``self`` to ``other``.

        Two derivations of one clip (e.g. a walk and the walk crouched: the same period and samples) mix sample by
        sample. Two different clips (e.g. a walk and a jog: other periods, other sample counts) mix by
        cycle phase ``u`` in [0, 1): the blended period ``P_w = (1 - w) P_self + w P_other`` sets
        ``K_w = round(P_w / control_dt)`` samples, each cycle is interpolated at ``u_k = k / K_w``, ``other``'s at
        ``u_k + du``, where ``du`` (``phase_offset``) puts its foot touch-downs on ``self``'s; joint velocities are
        central differences of the blended joints. The phase origin stays ``self``'s up to w = 1, so that a policy
        that learnt ``self`` sees the same phase throughout: the curriculum ends on ``other`` shifted by ``du``."""
        if other.control_dt != self.control_dt:
            raise GaitstackError(
                f"cannot blend reference '{Path(self.path).name}' (control step {self.control_dt} s) with "
                f"'{Path(other.path).name}' ({other.control_dt} s)",
                where=where,
                fix="Load both references on the same control grid (env.control_dt)",
            )
        w = float(np.clip(w, 0.0, 1.0))
        if other.samples != self.samples or other.period_s != self.period_s:
            return self._blended_by_phase(other, w, where)
        if w == 0.0:
            return self
        if w == 1.0:
            return other
        return self._mixed(other, self._arrays(), other._arrays(), w, (1.0 - w) * self.qd + w * other.qd, "")

    def _arrays(self) -> dict[str, np.ndarray]:
        """The per-sample arrays ``at_phases`` interpolates, as they are."""
        return {
            "q": self.q,
            "root_height": self.root_height,
            "root_quat": self.root_quat,
            "root_lin_vel": self.root_lin_vel,
            "root_ang_vel": self.root_ang_vel,
            "foot_contact": self.foot_contact,
        }

    def _mixed(
        self, other: ReferenceMotion, a: dict, b: dict, w: float, qd: np.ndarray | None, note: str
    ) -> ReferenceMotion:
        """``(1 - w) a + w b`` of two sample grids of equal length (``_arrays`` or ``at_phases``) as a cycle of the
        blended period and speed; ``qd`` None: central differences of the mixed joints."""
        sign = np.where(np.sum(a["root_quat"] * b["root_quat"], axis=1, keepdims=True) < 0, -1.0, 1.0)
        quat = (1.0 - w) * a["root_quat"] + w * sign * b["root_quat"]
        q = (1.0 - w) * a["q"] + w * b["q"]
        period = (1.0 - w) * self.period_s + w * other.period_s
        if qd is None:
            step = period / len(q)
            qd = (np.roll(q, -1, 0) - np.roll(q, 1, 0)) / (2.0 * step)
        return replace(
            self,
            path=f"{self.path} -> {other.path}{note} at {w:.3f}",
            period_s=float(period),
            speed=float((1.0 - w) * self.speed + w * other.speed),
            q=q,
            qd=qd,
            root_height=(1.0 - w) * a["root_height"] + w * b["root_height"],
            root_quat=quat / np.linalg.norm(quat, axis=1, keepdims=True),
            root_lin_vel=(1.0 - w) * a["root_lin_vel"] + w * b["root_lin_vel"],
            root_ang_vel=(1.0 - w) * a["root_ang_vel"] + w * b["root_ang_vel"],
            foot_contact=b["foot_contact"] if w >= 0.5 else a["foot_contact"],
            seam_error=max(self.seam_error, other.seam_error),
        )

    def touchdown_phases(self) -> np.ndarray:
        """(f,) cycle phase in [0, 1) of each foot's touch-down (its first 0 -> 1 contact change; NaN for a foot
        that never lands or never lifts)."""
        c = self.foot_contact.astype(int)
        onset = (c == 1) & (np.roll(c, 1, axis=0) == 0)  # (K, f)
        out = np.full(c.shape[1], np.nan)
        for f in range(c.shape[1]):
            k = np.flatnonzero(onset[:, f])
            if len(k):
                out[f] = k[0] / self.samples
        return out

    def phase_offset(self, other: ReferenceMotion, where: str = "env.imitation.blend_from") -> float:
        """``du`` in [0, 1): ``other``'s phase at ``self``'s phase ``u`` is ``u + du``, its touch-downs on
        ``self``'s (the circular mean over the feet of the touch-down phase differences)."""
        a, b = self.touchdown_phases(), other.touchdown_phases()
        ok = np.isfinite(a) & np.isfinite(b)
        if not ok.any():
            raise GaitstackError(
                f"cannot align reference '{Path(other.path).name}' on '{Path(self.path).name}': no foot lands and "
                "lifts in both cycles",
                where=where,
                fix="Blend references with foot contacts (env.imitation.contact_height sets the contact rule)",
            )
        angle = 2.0 * np.pi * (b[ok] - a[ok])
        return float(np.mod(np.arctan2(np.sin(angle).mean(), np.cos(angle).mean()) / (2.0 * np.pi), 1.0))

    def at_phases(self, u: np.ndarray) -> dict[str, np.ndarray]:
        """The cycle's arrays at phases u (K',) in [0, 1) (wrapped), by periodic linear interpolation (the pelvis
        orientation by nlerp, contacts from the nearest sample)."""
        x = np.mod(u, 1.0) * self.samples
        k0 = np.floor(x).astype(int) % self.samples
        k1 = (k0 + 1) % self.samples
        t = (x - np.floor(x))[:, None]

        def lerp(a: np.ndarray) -> np.ndarray:
            a2 = a.reshape(len(a), -1)
            return ((1.0 - t) * a2[k0] + t * a2[k1]).reshape((len(u), *a.shape[1:]))

        q1 = self.root_quat[k1] * np.where(np.sum(self.root_quat[k0] * self.root_quat[k1], 1, keepdims=True) < 0, -1, 1)
        quat = (1.0 - t) * self.root_quat[k0] + t * q1
        return {
            "q": lerp(self.q),
            "root_height": lerp(self.root_height),
            "root_quat": quat / np.linalg.norm(quat, axis=1, keepdims=True),
            "root_lin_vel": lerp(self.root_lin_vel),
            "root_ang_vel": lerp(self.root_ang_vel),
            "foot_contact": self.foot_contact[np.rint(x).astype(int) % self.samples],
        }

    def _blended_by_phase(self, other: ReferenceMotion, w: float, where: str) -> ReferenceMotion:
        """``blended`` for two different clips (see there)."""
        du = self.phase_offset(other, where)
        samples = max(2, int(round(((1.0 - w) * self.period_s + w * other.period_s) / self.control_dt)))
        u = np.arange(samples) / samples
        return self._mixed(other, self.at_phases(u), other.at_phases(u + du), w, None, f" (phase +{du:.3f})")

    @classmethod
    def from_file(
        cls,
        path: str | Path,
        model: mujoco.MjModel,
        robot: str,
        joint_names: list[str],
        joint_qpos: np.ndarray,
        base_qpos: int,
        foot_sites: np.ndarray,
        control_dt: float,
        contact_height: float = 0.03,
        where: str = "env.reference",
    ) -> ReferenceMotion:
        """Load, close the cycle, resample on ``control_dt`` and recompute contacts on ``model``.
        ``joint_qpos`` (n,) and ``foot_sites`` (f,) index the model; errors name ``where``."""
        file = Path(path)
        if not file.is_file():
            raise GaitstackError(
                f"reference motion '{path}' not found",
                where=where,
                fix="Make one with `gaitstack retarget CLIP --robot ROBOT --out FILE.npz`",
            )
        try:
            z = np.load(file, allow_pickle=False)
        except Exception as exc:
            raise GaitstackError(f"'{path}' is not an .npz reference: {exc}", where=where) from None
        with z:
            if "format" not in z.files or str(z["format"]) != FORMAT:
                raise GaitstackError(
                    f"'{path}' is not a {FORMAT} file (arrays: {sorted(z.files)})",
                    where=where,
                    fix="Make it with `gaitstack retarget`",
                )
            ref_robot = str(z["robot"])
            if ref_robot != robot:
                raise GaitstackError(
                    f"reference '{file.name}' was made for robot '{ref_robot}', the environment's robot is '{robot}'",
                    where=where,
                    fix=f"Retarget the clip onto '{robot}' (`gaitstack retarget CLIP --robot {robot}`)",
                )
            names = [str(s) for s in z["joint_names"]]
            if names != list(joint_names):
                raise GaitstackError(
                    f"reference joints {names} differ from robot '{robot}''s {list(joint_names)}",
                    where=where,
                    fix="Retarget the clip again with this robot's robot.toml",
                )
            fps, q, root_pos, root_quat = float(z["fps"]), np.asarray(z["q"], float), z["root_pos"], z["root_quat"]
            root_ground = np.asarray(z["root_ground"], float) if "root_ground" in z.files else None
            source_contact = np.asarray(z["foot_contact"], bool) if "foot_contact" in z.files else None
        T = len(q)
        if T < 3 or not np.all(np.isfinite(q)):
            raise GaitstackError(f"reference has {T} frames or non-finite joint values", where=where)
        period = (T - 1) / fps
        delta = q[-1] - q[0]
        q_cyc = q - delta[None, :] * (np.arange(T) / (T - 1))[:, None]  # (T, n)
        # heading of the cycle: direction of travel of the pelvis, removed from orientation and velocity
        travel = root_pos[-1, :2] - root_pos[0, :2]
        heading = float(np.arctan2(travel[1], travel[0])) if np.linalg.norm(travel) > 0.05 else 0.0
        speed = float(np.linalg.norm(travel) / period)
        K = max(2, int(round(period / control_dt)))
        t_src = np.arange(T) / fps
        t_dst = np.arange(K) * (period / K)
        q_k = np.stack([np.interp(t_dst, t_src, q_cyc[:, j]) for j in range(q.shape[1])], -1)  # (K, n)
        step = period / K
        qd_k = (np.roll(q_k, -1, 0) - np.roll(q_k, 1, 0)) / (2 * step)
        height = np.interp(t_dst, t_src, root_pos[:, 2] - (root_ground if root_ground is not None else 0.0))
        quat = _quat_mul(_yaw_quat(-heading), _slerp_grid(root_quat, t_src, t_dst))  # (K, 4)
        c, s = np.cos(-heading), np.sin(-heading)
        xy = root_pos[:, :2] @ np.array([[c, s], [-s, c]])  # rotated into the heading frame
        pos = np.stack(
            [
                np.interp(t_dst, t_src, xy[:, 0]),
                np.interp(t_dst, t_src, xy[:, 1]),
                np.interp(t_dst, t_src, root_pos[:, 2]),
            ],
            -1,
        )  # absolute z: climbs on an incline
        vel = np.gradient(pos, step, axis=0)
        rel = _quat_mul(_quat_conj(quat), np.roll(quat, -1, 0))  # body-frame increment (K, 4)
        rel[-1] = rel[-2]
        rel *= np.sign(rel[:, :1] + 1e-12)
        ang = 2.0 * rel[:, 1:] / step  # small-angle rotation vector rate, body frame [rad/s]
        if root_ground is not None and source_contact is not None and source_contact.shape[1] == len(foot_sites):
            nearest = np.minimum(np.round(t_dst * fps).astype(int), T - 1)
            contact = source_contact[nearest]
        else:
            contact = cls._contacts(model, q_k, height, quat, joint_qpos, base_qpos, foot_sites, contact_height)
        return cls(
            str(file),
            robot,
            control_dt,
            period,
            speed,
            q_k,
            qd_k,
            height,
            quat,
            vel,
            ang,
            contact,
            float(np.abs(delta).max()),
        )

    @staticmethod
    def _sole_heights(model, q, height, quat, joint_qpos, base_qpos, foot_sites) -> np.ndarray:
        """(K, f) height of each foot's sole site over the floor at every sample [m] (forward kinematics)."""
        data = mujoco.MjData(model)
        z = np.zeros((len(q), len(foot_sites)))
        for k in range(len(q)):
            data.qpos[base_qpos : base_qpos + 3] = (0.0, 0.0, height[k])
            data.qpos[base_qpos + 3 : base_qpos + 7] = quat[k]
            data.qpos[joint_qpos] = q[k]
            mujoco.mj_kinematics(model, data)
            z[k] = data.site_xpos[foot_sites, 2]
        return z

    @classmethod
    def _contacts(cls, model, q, height, quat, joint_qpos, base_qpos, foot_sites, contact_height) -> np.ndarray:
        z = cls._sole_heights(model, q, height, quat, joint_qpos, base_qpos, foot_sites)
        return z <= z.min(axis=0, keepdims=True) + contact_height

    def out_of_the_floor(self, model, joint_qpos, base_qpos, foot_sites) -> ReferenceMotion:
        """This cycle with the pelvis raised at every sample where a sole site is below the floor, by that much.
        Mixing the joints of two clips bends the legs of neither: halfway from the walk to the jog the soles reach
        3 cm under the floor, where a reference-state start would put them."""
        z = self._sole_heights(model, self.q, self.root_height, self.root_quat, joint_qpos, base_qpos, foot_sites)
        lift = np.maximum(-z.min(axis=1), 0.0)
        return self if not lift.any() else replace(self, root_height=self.root_height + lift)

    def index(self, phase_s: np.ndarray) -> np.ndarray:
        """Sample index (B,) of cycle times phase_s (B,) [s] (wrapped into [0, P))."""
        return (np.floor(np.mod(phase_s, self.period_s) / self.period_s * self.samples).astype(int)) % self.samples

    def phase_angle(self, phase_s: np.ndarray) -> np.ndarray:
        """Cycle phase (B,) in [0, 2 pi) [rad]."""
        return 2.0 * np.pi * np.mod(phase_s, self.period_s) / self.period_s
