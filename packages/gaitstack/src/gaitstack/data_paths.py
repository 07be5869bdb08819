"""Third-party data (real maps, mocap clips) lives outside the project, in a folder the user names
with one environment variable, ``GAITSTACK_DATA``. Manifests name files in it as
``${GAITSTACK_DATA}/maps/turtlebot3_world/map.yaml``; the manifest loader expands the variable in
every string value (and only this variable), and a manifest that needs it while it is unset fails
validation with a message naming the key and the variable. Tests that read such data skip, with a
reason, when it is unset (:func:`data_dir`).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from gaitstack.errors import ManifestError

DATA_VARIABLE = "GAITSTACK_DATA"
PLACEHOLDER = "${" + DATA_VARIABLE + "}"


def data_dir() -> Path | None:
    """The folder ``GAITSTACK_DATA`` names, or None when it is unset or empty."""
    value = os.environ.get(DATA_VARIABLE, "").strip()
    return Path(value).expanduser() if value else None


def expand_data_paths(raw: Any, source: str = "manifest", where: str = "") -> Any:
    """``raw`` (a parsed manifest: dicts, lists, scalars) with ``${GAITSTACK_DATA}`` replaced in every
    string; a ManifestError naming the key when a string needs the variable and it is unset."""
    if isinstance(raw, dict):
        return {k: expand_data_paths(v, source, f"{where}.{k}" if where else str(k)) for k, v in raw.items()}
    if isinstance(raw, list):
        return [expand_data_paths(v, source, f"{where}[{i}]") for i, v in enumerate(raw)]
    if isinstance(raw, str) and PLACEHOLDER in raw:
        folder = data_dir()
        if folder is None:
            raise ManifestError(
                f"'{raw}' names {PLACEHOLDER}, and the environment variable {DATA_VARIABLE} is not set",
                where=f"{source}: {where}",
                fix=f"export {DATA_VARIABLE}=/path/to/your/data (the folder holding maps/ and mocap/; see the README)",
            )
        return raw.replace(PLACEHOLDER, str(folder))
    return raw
