"""Load any supported clip by its file name."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from gaitstack import GaitstackError

from gaitstack_retarget.asf_amc_loader import load_asf_amc
from gaitstack_retarget.bvh_loader import load_bvh
from gaitstack_retarget.deepmimic_loader import load_deepmimic
from gaitstack_retarget.motion_clip import MotionClip

FORMATS = ("DeepMimic .txt/.json", ".bvh", ".amc (with the .asf beside it or given)")


PARSER_ERRORS = (
    ValueError,
    IndexError,
    KeyError,
    TypeError,
    ZeroDivisionError,
    UnicodeDecodeError,
    OverflowError,
    AttributeError,
    RecursionError,
)
"""What a parser raises on a malformed file (json.JSONDecodeError is a ValueError)."""


AMC_FPS = 120.0
"""The frame rate of an AMC file, which does not record one (CMU's and HDM05's captures)."""


def load_clip(
    path: str | Path, *, skeleton: str | Path | None = None, units: str = "auto", amc_fps: float = AMC_FPS
) -> MotionClip:
    """The clip in ``path``, checked: a malformed file of any supported format is a GaitstackError that
    names the file and what the parser met (never a traceback), and a clip without at least two
    frames, a positive frame rate and finite values is refused. ``amc_fps`` is the frame rate of an
    AMC clip (the file does not say)."""
    path = Path(path)
    if not path.is_file():
        raise GaitstackError(
            f"clip '{path}' does not exist" + (" (it is a folder)" if path.is_dir() else ""),
            where=str(path),
            fix="Name a clip file: " + ", ".join(FORMATS),
        )
    try:
        with np.errstate(all="ignore"):  # overflow in a bad file is refused below, not warned about
            clip = _load(path, skeleton, units, amc_fps)
    except GaitstackError:
        raise
    except PARSER_ERRORS as exc:
        detail = str(exc).strip().splitlines()[0][:200] if str(exc).strip() else ""
        if isinstance(exc, UnicodeDecodeError):
            detail = f"not UTF-8 text ({exc.reason} at byte {exc.start})"
        raise GaitstackError(
            f"cannot parse the clip: {type(exc).__name__}" + (f": {detail}" if detail else ""),
            where=str(path),
            fix="Check the file is a complete, valid " + ", ".join(FORMATS),
        ) from None
    _check(clip, path)
    return clip


def _check(clip: MotionClip, path: Path) -> None:
    import numpy as np

    if not (np.isfinite(clip.fps) and clip.fps > 0):
        raise GaitstackError(
            f"the clip's frame rate is {clip.fps} frames/s; it must be finite and positive",
            where=str(path),
            fix="Fix its frame time (BVH 'Frame Time:', DeepMimic frame durations)",
        )
    if clip.n_frames < 2:
        raise GaitstackError(f"the clip has {clip.n_frames} frame(s); retargeting needs at least 2", where=str(path))
    if np.all(np.isfinite(clip.root_pos)) and np.abs(clip.root_pos).max() > 1e4:
        raise GaitstackError(
            f"the clip's root moves {np.abs(clip.root_pos).max():.3g} m from the origin; a capture stays within 10 km",
            where=str(path),
            fix="Check the file's units (--units) and its position channels",
        )
    for name in ("root_pos", "root_rot", "local_rot"):
        if not np.all(np.isfinite(getattr(clip, name))):
            raise GaitstackError(
                f"the clip's {name} holds NaN or inf values",
                where=str(path),
                fix="Clean the file or crop the bad frames",
            )


def _load(path: Path, skeleton: str | Path | None, units: str, amc_fps: float) -> MotionClip:
    suffix = path.suffix.lower()
    if suffix in (".txt", ".json"):
        return load_deepmimic(path, skeleton)
    if suffix == ".bvh":
        return load_bvh(path, units=units)
    if suffix == ".amc":
        asf = Path(skeleton) if skeleton else next(iter(sorted(path.parent.glob("*.asf"))), None)
        if asf is None:
            raise GaitstackError("an AMC clip needs its ASF skeleton", where=str(path), fix="Pass --skeleton FILE.asf")
        return load_asf_amc(asf, path, fps=amc_fps)
    raise GaitstackError(f"unknown clip format '{suffix}'", where=str(path), choices=FORMATS)
