"""Offscreen RGB, metric depth and geom labels of one camera.

``mujoco.Renderer`` renders colour, depth or segmentation, one per call and one mode at a time; a
camera sensor wants all three of the same instant. This class drives MuJoCo's public rendering API
(``mjv_updateScene``, ``mjr_render``, ``mjr_readPixels``) directly: one scene update serves a colour
pass (RGB) and a segmentation pass (``mjRND_SEGMENT | mjRND_IDCOLOR``) that returns per-pixel geom
ids and the depth buffer together.

Depth: MuJoCo renders with reversed Z, so the buffer value ``b`` maps to metric z-depth
``d = D / (b + C)`` with ``C = -0.5 c - 0.5``, ``D = -0.5 d0`` from the OpenGL frustum terms
``c = -(f + n) / (f - n)``, ``d0 = -2 f n / (f - n)`` and ``n = znear * extent``, ``f = zfar * extent``.
"""

from __future__ import annotations

import mujoco
import numpy as np

from gaitstack.errors import GaitstackError


def gl_context_error() -> str | None:
    """None when an offscreen GL context can be made here, else the reason (for skips and errors)."""
    try:
        context = mujoco.GLContext(16, 16)
        context.make_current()
        context.free()
    except Exception as exc:  # no EGL / OSMesa / display
        return f"no offscreen GL context ({type(exc).__name__}: {exc}); set MUJOCO_GL=egl and install libegl1"
    return None


class OffscreenRGBD:
    """Renders camera ``camera_id`` of ``model`` at ``width`` x ``height`` pixels.

    ``render(data)`` returns ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 [m] (z-depth along the
    optical axis; ``inf`` where nothing is hit within ``zfar``) and ``labels`` (H, W) int32 geom ids
    (-1 where no geom is seen). Row 0 is the top of the image.
    """

    def __init__(self, model: mujoco.MjModel, camera_id: int, width: int, height: int) -> None:
        buffer = (model.vis.global_.offwidth, model.vis.global_.offheight)
        if width > buffer[0] or height > buffer[1]:
            raise GaitstackError(
                f"a {width} x {height} image is larger than the model's offscreen buffer {buffer[0]} x {buffer[1]}",
                where="sensors.params.width/height",
                fix="Lower the resolution, or raise <visual><global offwidth offheight> in the MJCF",
            )
        self.model, self.width, self.height = model, width, height
        try:
            self._gl: mujoco.GLContext | None = mujoco.GLContext(width, height)
            self._gl.make_current()
        except Exception as exc:  # no EGL / OSMesa / display
            self._gl = None
            raise GaitstackError(
                f"no offscreen GL context ({type(exc).__name__}: {exc})",
                where="sensors",
                fix="Run where MuJoCo can render offscreen (MUJOCO_GL=egl, Debian's libegl1)",
            ) from None
        self._scene = mujoco.MjvScene(model, maxgeom=20_000)
        self._context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._context)
        self._context.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR  # reversed Z: precise far away
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._option = mujoco.MjvOption()
        self._perturb = mujoco.MjvPerturb()
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._camera.fixedcamid = camera_id
        self._rgb = np.empty((height, width, 3), dtype=np.uint8)
        self._ids = np.empty((height, width, 3), dtype=np.uint8)
        self._z = np.empty((height, width), dtype=np.float32)
        extent = model.stat.extent
        near, far = np.float32(model.vis.map.znear * extent), np.float32(model.vis.map.zfar * extent)
        c = -(far + near) / (far - near)
        d = -(np.float32(2) * far * near) / (far - near)
        self._c, self._d, self._far = np.float32(-0.5) * c - np.float32(0.5), np.float32(-0.5) * d, float(far)

    def render(self, data: mujoco.MjData) -> dict[str, np.ndarray]:
        if self._gl is None:
            raise GaitstackError("render after close()", where="sensors")
        self._gl.make_current()
        mujoco.mjv_updateScene(
            self.model, data, self._option, self._perturb, self._camera, mujoco.mjtCatBit.mjCAT_ALL, self._scene
        )
        mujoco.mjr_render(self._rect, self._scene, self._context)
        mujoco.mjr_readPixels(self._rgb, None, self._rect, self._context)
        rgb = np.flipud(self._rgb).copy()
        flags = self._scene.flags.copy()
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = True
        self._scene.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = True
        try:
            mujoco.mjr_render(self._rect, self._scene, self._context)
            mujoco.mjr_readPixels(self._ids, self._z, self._rect, self._context)
        finally:
            np.copyto(self._scene.flags, flags)
        depth = (self._d / (self._z.astype(np.float64) + self._c)).astype(np.float32)
        depth[depth >= self._far * 0.999] = np.inf
        return {"rgb": rgb, "depth": np.flipud(depth).copy(), "labels": np.flipud(self._labels()).copy()}

    def _labels(self) -> np.ndarray:
        """Geom id per pixel from the segmentation colours (segid + 1 in 24 bits; 0 is background)."""
        ids = self._ids.astype(np.int32)
        segid = ids[..., 0] + ids[..., 1] * 256 + ids[..., 2] * 65536
        lookup = np.full(self._scene.ngeom + 1, -1, dtype=np.int32)
        for g in self._scene.geoms[: self._scene.ngeom]:
            if g.segid >= 0 and g.objtype == mujoco.mjtObj.mjOBJ_GEOM:
                lookup[g.segid + 1] = g.objid
        return lookup[np.clip(segid, 0, len(lookup) - 1)]

    def close(self) -> None:
        """Free the GL objects in this renderer's own context. Freeing them while another renderer's
        context is current (what garbage collection of an unclosed MjrContext does) deletes that
        renderer's objects of the same ids instead, so every renderer closes itself, also on collection."""
        gl = getattr(self, "_gl", None)
        if gl is not None:
            gl.make_current()
            self._context.free()
            gl.free()
            self._gl = None

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # interpreter shutdown: GL may already be gone
            pass
