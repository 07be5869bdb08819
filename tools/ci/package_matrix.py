"""The CI package matrix, derived from the workspace: one line per published member,
``<dir>|<local dirs to install, itself first>|<PyPI test requirements>``.

Local dirs are the member and every workspace package it needs for its tests, transitively through
``project.dependencies`` and its ``test`` dependency group; PyPI test requirements are the rest of
that group. A new package under packages/ joins the matrix by existing.

    uv run python tools/ci/package_matrix.py                 # dirs
    uv run python tools/ci/package_matrix.py --wheels dist   # the wheels CI installs per package
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def members() -> dict[str, Path]:
    root = tomllib.loads((ROOT / "pyproject.toml").read_text())
    out: dict[str, Path] = {}
    for pattern in root["tool"]["uv"]["workspace"]["members"]:
        for folder in sorted(ROOT.glob(pattern)):
            if (folder / "pyproject.toml").is_file():
                out[tomllib.loads((folder / "pyproject.toml").read_text())["project"]["name"]] = folder
    return out


def _name(requirement: str) -> str:
    return re.split(r"[\s<>=!~;\[]", requirement, maxsplit=1)[0].lower()


def matrix() -> list[tuple[Path, list[Path], list[str]]]:
    found = members()
    meta = {name: tomllib.loads((folder / "pyproject.toml").read_text()) for name, folder in found.items()}
    rows = []
    for name, folder in found.items():
        test = meta[name].get("dependency-groups", {}).get("test", [])
        pypi = [r for r in test if _name(r) not in found]
        todo = [name] + [_name(r) for r in test if _name(r) in found]
        local: list[str] = []
        while todo:
            dep = todo.pop(0)
            if dep in local:
                continue
            local.append(dep)
            todo += [_name(r) for r in meta[dep]["project"].get("dependencies", []) if _name(r) in found]
        rows.append((folder, [found[d] for d in local], pypi))
    return rows


def wheel_name(folder: Path) -> str:
    """The wheel file name of a member (pure Python: py3-none-any)."""
    project = tomllib.loads((folder / "pyproject.toml").read_text())["project"]
    return f"{project['name'].replace('-', '_')}-{project['version']}-py3-none-any.whl"


if __name__ == "__main__":
    import sys

    if len(sys.argv) == 3 and sys.argv[1] == "--wheels":  # <dir>|<wheel paths, the first with [test]>
        dist = Path(sys.argv[2])
        for folder, local, _ in matrix():
            test = (
                "[test]"
                if tomllib.loads((folder / "pyproject.toml").read_text())["project"]
                .get("optional-dependencies", {})
                .get("test")
                else ""
            )
            wheels = [f"{dist / wheel_name(local[0])}{test}", *(str(dist / wheel_name(d)) for d in local[1:])]
            print(f"{folder.relative_to(ROOT)}|{' '.join(wheels)}")
    else:
        for folder, local, pypi in matrix():
            print(f"{folder.relative_to(ROOT)}|{' '.join(str(p.relative_to(ROOT)) for p in local)}|{' '.join(pypi)}")
