"""Offscreen MP4 rendering of a run (MuJoCo's renderer; ``MUJOCO_GL=egl`` on headless machines)."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from gaitstack.errors import GaitstackError


def gl_available() -> tuple[bool, str]:
    """Whether an offscreen GL context can be made here, and why not."""
    from gaitstack.sensors.offscreen_rgbd import gl_context_error

    reason = gl_context_error()
    return reason is None, reason or ""


def _overlay(frame: np.ndarray, text: str) -> np.ndarray:
    """``text`` on a dark band at the top-left of ``frame`` (H, W, 3) uint8 (Pillow, which matplotlib
    already needs)."""
    from PIL import Image, ImageDraw

    image = Image.fromarray(frame)
    draw = ImageDraw.Draw(image)
    left, top, right, bottom = draw.textbbox((8, 6), text)
    draw.rectangle((4, 3, right + 4, bottom + 3), fill=(0, 0, 0))
    draw.text((8, 6), text, fill=(255, 255, 255))
    return np.asarray(image)


class VideoRecorder:
    """Grabs a frame every ``1 / fps`` simulated seconds from the tracking camera."""

    def __init__(self, model: mujoco.MjModel, path: Path, fps: int = 30, width: int = 640, height: int = 480) -> None:
        try:
            self._renderer = mujoco.Renderer(model, height, width)
        except Exception as exc:
            raise GaitstackError(
                f"cannot render video: no offscreen GL context ({type(exc).__name__}: {exc})",
                where="run.video",
                fix="Set MUJOCO_GL=egl (Debian: apt-get install libegl1 libgl1) or set run.video = false",
            ) from None
        self.path = path
        self.fps = fps
        self._next_t = 0.0
        self._frames: list[np.ndarray] = []
        self._camera = "gaitstack_track"

    def maybe_capture(self, data: mujoco.MjData, label: str = "") -> None:
        """Grab a frame when it is due; ``label`` (e.g. the command and the active gait) is drawn in the
        top-left corner after the simulated time."""
        if data.time + 1e-9 < self._next_t:
            return
        self._next_t += 1.0 / self.fps
        self._renderer.update_scene(data, camera=self._camera)
        frame = self._renderer.render().copy()
        self._frames.append(_overlay(frame, f"t = {data.time:6.2f} s" + (f"   {label}" if label else "")))

    def close(self) -> Path | None:
        self._renderer.close()
        if not self._frames:
            return None
        import imageio.v2 as imageio

        imageio.mimwrite(self.path, list(self._frames), fps=self.fps, macro_block_size=1)
        return self.path
