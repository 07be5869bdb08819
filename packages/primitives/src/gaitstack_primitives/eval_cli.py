"""``gaitstack eval MANIFEST``: see :mod:`.primitive_eval`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def add_eval_command(app: typer.Typer) -> None:
    @app.command("eval")
    def eval_command(
        manifest: Annotated[Path, typer.Argument(help="manifest whose controller is a primitive")],
        episodes: Annotated[int, typer.Option("--episodes", min=1, help="evaluation episodes")] = 20,
        out: Annotated[Path | None, typer.Option("--out", help="folder (default runs/eval-<name>/)")] = None,
        video: Annotated[bool, typer.Option("--video", help="MP4 of the first episode")] = False,
        set_: Annotated[list[str] | None, typer.Option("--set", metavar="KEY=VALUE", help="override a key")] = None,
        cross_x: Annotated[
            float | None,
            typer.Option("--cross-x", help="an episode crosses when its base passes this world x [m] without falling"),
        ] = None,
    ) -> None:
        """Replay a primitive over several episodes: falls, |vx error|, lateral drift, terrain features touched,
        crossings (--cross-x), automaton windows."""
        from gaitstack import console, parse_overrides

        from gaitstack_primitives.primitive_eval import evaluate_manifest

        summary = evaluate_manifest(
            manifest, episodes, out, video=video, overrides=parse_overrides(set_), cross_x=cross_x
        )
        for key, value in summary.items():
            console.print(f"{key}: {value:.4g}" if isinstance(value, float) else f"{key}: {value}")
