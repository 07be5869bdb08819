"""``gaitstack perception dataset | eval``."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated

import typer


def _size(text: str) -> tuple[int, int]:
    from gaitstack import GaitstackError

    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise GaitstackError(
            f"expected WIDTHxHEIGHT, got '{text}'", where="--size", fix="For example --size 160x120"
        ) from None
    if not (16 <= w <= 1280 and 16 <= h <= 960):
        raise GaitstackError(f"{w}x{h} is outside 16x16 .. 1280x960", where="--size")
    return w, h


def add_perception_commands(app: typer.Typer) -> None:
    group = typer.Typer(help="Terrain perception: rendered data sets and held-out evaluation.", no_args_is_help=True)

    @group.command("dataset")
    def dataset(
        out: Annotated[Path, typer.Option("--out", help="data set folder (annotations.json, images/, depth/)")],
        scenes: Annotated[int, typer.Option("--scenes", min=1, help="warehouse scenes to render")] = 100,
        seed: Annotated[
            int, typer.Option("--seed", min=0, help="first scene seed (held-out scenes start at 1000000)")
        ] = 0,
        frames: Annotated[int, typer.Option("--frames", min=1, help="camera poses per scene")] = 2,
        size: Annotated[str, typer.Option("--size", help="image WIDTHxHEIGHT")] = "160x120",
        noise: Annotated[str, typer.Option("--noise", help="depth noise profile: none, light or heavy")] = "none",
    ) -> None:
        """Render warehouse scenes with exact labels into a COCO instance-segmentation data set."""
        from gaitstack import NOISE_PROFILES, GaitstackError, console
        from rich.progress import Progress

        from gaitstack_perception.coco_dataset import write_dataset
        from gaitstack_perception.threads import pin_threads

        if noise not in NOISE_PROFILES:
            raise GaitstackError(f"unknown noise profile '{noise}'", where="--noise", choices=NOISE_PROFILES, got=noise)
        pin_threads()
        with Progress(console=console, transient=True) as bar:
            task = bar.add_task("rendering", total=scenes * frames)
            coco = write_dataset(
                out,
                scenes,
                seed=seed,
                frames_per_scene=frames,
                size=_size(size),
                noise=noise,
                progress=lambda k, n: bar.update(task, completed=k),
            )
        console.print(f"{len(coco['images'])} images, {len(coco['annotations'])} masks: {out}")

    @group.command("eval")
    def evaluate(
        scenes: Annotated[int, typer.Option("--scenes", min=1, help="held-out scenes (2 frames each)")] = 100,
        out: Annotated[Path | None, typer.Option("--out", help="folder for results.json and table.md")] = None,
        size: Annotated[str, typer.Option("--size", help="image WIDTHxHEIGHT")] = "160x120",
    ) -> None:
        """Terrain class accuracy, passable IoU, boundary error and mask AP (pycocotools) of every
        backend on held-out scenes, clean and under heavy noise, beside the published rows."""
        from gaitstack import console
        from rich.progress import Progress

        from gaitstack_perception.backend_table import PUBLISHED, markdown_table
        from gaitstack_perception.depth_geometry import DepthGeometry
        from gaitstack_perception.perception_eval import evaluate_backend
        from gaitstack_perception.threads import pin_threads

        pin_threads()
        from gaitstack_perception.segmenter import MODELS, Segmenter

        rows = dict(PUBLISHED)
        notes = {name: "their real images" for name in PUBLISHED}
        terrain = {}
        geometry_note = "no object classes: floor, slope, steps only (mAP over those three)"
        backends = [("depth-geometry", DepthGeometry, ("floor", "slope", "steps"), geometry_note)]
        if (MODELS / "segmenter.onnx").is_file():
            note = "instances of all six classes; terrain fields from depth-geometry"
            backends.append(("segmenter", Segmenter, None, note))
        else:
            rows["segmenter"] = {}
            notes["segmenter"] = "no model file: train one (gaitstack perception train)"
        with Progress(console=console, transient=True) as bar:
            for backend, make, classes, note in backends:
                for noise in ("none", "heavy"):
                    task = bar.add_task(f"{backend}, noise {noise}", total=scenes * 2)
                    scores, ap = evaluate_backend(
                        make(),
                        scenes,
                        noise=noise,
                        size=_size(size),
                        classes=classes,
                        progress=lambda k, n, t=task: bar.update(t, completed=k),
                    )
                    name = f"{backend} ({'clean' if noise == 'none' else 'heavy noise'})"
                    rows[name], notes[name] = ap, note
                    if backend == "depth-geometry":  # the segmenter's terrain fields are depth-geometry's
                        terrain[name] = scores.summary()
        table = markdown_table(rows, notes)
        from rich.markup import escape

        console.print(escape(table))
        lines = [
            "",
            "| backend | frames | class accuracy | passable IoU | boundary MAE [m] | ms/frame |",
            "|---|---|---|---|---|---|",
        ]
        for name, s in terrain.items():
            lines.append(
                f"| {name} | {s['frames']} | {s['class_accuracy']:.3f} | {s['passable_iou']:.3f} | "
                f"{s['boundary_mae_m']:.3f} | {s['ms_per_frame_median']:.1f} |"
            )
        console.print(escape("\n".join(lines)))
        if out is not None:
            out.mkdir(parents=True, exist_ok=True)
            clean = {
                k: ({m: (None if isinstance(v, float) and math.isnan(v) else v) for m, v in r.items()})
                for k, r in rows.items()
            }
            (out / "results.json").write_text(
                json.dumps({"mask_ap": clean, "terrain": terrain, "scenes": scenes}, indent=1)
            )
            (out / "table.md").write_text(table + "\n" + "\n".join(lines) + "\n")
            console.print(f"written: {out}")

    @group.command("train")
    def train(
        data: Annotated[
            list[Path], typer.Option("--data", help="training data set (gaitstack perception dataset); repeat to pool")
        ],
        out: Annotated[Path, typer.Option("--out", help="folder for segmenter.onnx, .json and .safetensors")],
        epochs: Annotated[int, typer.Option("--epochs", min=1, help="passes over the data")] = 12,
        batch: Annotated[int, typer.Option("--batch", min=1, help="images per step")] = 16,
        lr: Annotated[float, typer.Option("--lr", min=1e-6, max=1.0, help="peak learning rate (one-cycle)")] = 3e-3,
        width: Annotated[int, typer.Option("--width", min=4, max=64, help="channels of the first level")] = 16,
        instance_heads: Annotated[
            bool,
            typer.Option(
                "--instance-heads",
                help="also learn centre heat map and offsets, to group shelves, hydrants and exit signs by "
                "centre votes (experimental: not better than connected components yet)",
            ),
        ] = False,
        init: Annotated[
            Path | None,
            typer.Option("--init", help="start from another training's weights (its folder or .safetensors)"),
        ] = None,
    ) -> None:
        """Train the segmenter (torch, one thread) and export it to ONNX (checked against torch)."""
        # torch's compiler stack must load before any GL context exists in the process (importing it
        # after EGL was initialised crashes in its CUDA bindings); this command renders nothing itself
        import torch._dynamo  # noqa: F401
        from gaitstack import console
        from rich.progress import Progress

        from gaitstack_perception.segmenter_training import train_segmenter

        with Progress(console=console, transient=True) as bar:
            task = bar.add_task("training", total=1)
            record = train_segmenter(
                data,
                out,
                epochs=epochs,
                batch=batch,
                lr=lr,
                width=width,
                init=init,
                instance_heads=instance_heads,
                progress=lambda k, n, loss: bar.update(task, total=n, completed=k, description=f"loss {loss:.3f}"),
            )
        console.print(
            f"{record['parameters']} parameters, {record['train_frames']} frames, {record['train_seconds']:.0f} s; "
            f"ONNX vs torch {record['onnx_vs_torch_max_abs']:.2e}: {out}"
        )

    app.add_typer(group, name="perception")
