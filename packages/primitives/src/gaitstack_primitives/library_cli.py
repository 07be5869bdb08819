"""``gaitstack primitives list`` and ``gaitstack primitives add RUN``: the gait library from the CLI.

Training writes a primitive into its run folder (``<out>/library/<name>/``); ``add`` promotes it into
a gait library: it copies only what running needs, ``policy.onnx`` (normaliser inside the graph)
and ``primitive.json`` (and ``reference.npz``, the reference cycle, for imitation primitives), after checking that the two describe the same policy. The library is
``--library DIR``, else the first folder of ``GAITSTACK_PRIMITIVE_PATH``.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Annotated

import typer
from gaitstack import GaitstackError

LIBRARY_FILES = ("policy.onnx", "primitive.json")


def find_result(run: Path) -> Path:
    """The primitive folder inside a run folder (``run`` itself, or the one entry of ``run/library``)."""
    if (run / "primitive.json").is_file():
        return run
    found = sorted(p.parent for p in run.glob("library/*/primitive.json"))
    if len(found) == 1:
        return found[0]
    raise GaitstackError(
        f"'{run}' holds {len(found) or 'no'} trained primitives",
        where="RUN",
        choices=[p.name for p in found] or None,
        fix="Name a run folder of `gaitstack train` (or the primitive folder inside its library/)",
    )


def add_primitive(run: Path, library: Path, force: bool = False) -> Path:
    """Copy the primitive of ``run`` into ``library/<name>/``; returns that folder."""
    from gaitstack_primitives.policy_export import OnnxPolicy

    src = find_result(run)
    for name in LIBRARY_FILES:
        if not (src / name).is_file():
            raise GaitstackError(f"'{src}' has no {name}", where="RUN", fix="Train it again with `gaitstack train`")
    meta = json.loads((src / "primitive.json").read_text())
    size = OnnxPolicy(src / "policy.onnx").obs_size
    if size != meta["observation"]["size"]:
        raise GaitstackError(
            f"policy.onnx takes {size} inputs, primitive.json describes {meta['observation']['size']}", where=str(src)
        )
    dest = library / meta["name"]
    if dest.exists() and not force:
        raise GaitstackError(
            f"the library already holds '{meta['name']}'", where=str(dest), fix="Pass --force to replace it"
        )
    dest.mkdir(parents=True, exist_ok=True)
    extra = [meta["reference"]["file"]] if meta.get("reference") else []
    for name in (*LIBRARY_FILES, *extra):
        shutil.copy2(src / name, dest / name)
    return dest


def add_library_commands(app: typer.Typer) -> None:
    group = typer.Typer(help="The gait library: list primitives, promote a trained one.", no_args_is_help=True)

    @group.command("list")
    def list_command() -> None:
        """Primitives the library search path finds (GAITSTACK_PRIMITIVE_PATH, then the packaged library)."""
        from gaitstack import console

        from gaitstack_primitives.gait_library import find_primitive, library_dirs

        for folder in library_dirs():
            for entry in sorted(folder.glob("*/primitive.json")) if folder.is_dir() else []:
                prim = find_primitive(str(entry.parent))
                console.print(f"{prim.name}: robot {prim.meta['robot']}, gait {prim.meta['gait']} ({entry.parent})")

    @group.command("add")
    def add_command(
        run: Annotated[Path, typer.Argument(help="run folder of `gaitstack train` (or its primitive folder)")],
        library: Annotated[
            Path | None,
            typer.Option("--library", help="gait library folder (default: the first of GAITSTACK_PRIMITIVE_PATH)"),
        ] = None,
        force: Annotated[bool, typer.Option("--force", help="replace an entry of the same name")] = False,
    ) -> None:
        """Promote a trained primitive into a gait library (policy.onnx + primitive.json only)."""
        from gaitstack import console

        if library is None:
            paths = [p for p in os.environ.get("GAITSTACK_PRIMITIVE_PATH", "").split(os.pathsep) if p]
            if not paths:
                raise GaitstackError(
                    "no library folder given",
                    where="--library",
                    fix="Pass --library DIR, or set GAITSTACK_PRIMITIVE_PATH",
                )
            library = Path(paths[0])
        console.print(f"added: {add_primitive(run, library, force)}")

    app.add_typer(group, name="primitives")
