"""Load any supported clip by its file name."""

from __future__ import annotations

from pathlib import Path

from gaitstack import GaitstackError

from gaitstack_retarget.asf_amc_loader import load_asf_amc
from gaitstack_retarget.bvh_loader import load_bvh
from gaitstack_retarget.deepmimic_loader import load_deepmimic
from gaitstack_retarget.motion_clip import MotionClip

FORMATS = ("DeepMimic .txt/.json", ".bvh", ".amc (with the .asf beside it or given)")


def load_clip(path: str | Path, *, skeleton: str | Path | None = None, units: str = "cm") -> MotionClip:
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".txt", ".json"):
        return load_deepmimic(path, skeleton)
    if suffix == ".bvh":
        return load_bvh(path, units=units)
    if suffix == ".amc":
        asf = Path(skeleton) if skeleton else next(iter(sorted(path.parent.glob("*.asf"))), None)
        if asf is None:
            raise GaitstackError("an AMC clip needs its ASF skeleton", where=str(path), fix="Pass --skeleton FILE.asf")
        return load_asf_amc(asf, path)
    raise GaitstackError(f"unknown clip format '{suffix}'", where=str(path), choices=FORMATS)
