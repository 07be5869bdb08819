"""The ``gaitstack`` command line.

User mistakes (unknown names, bad parameters, missing files, malformed TOML, broken robot files)
print one paragraph to stderr and exit with code 2; they never show a traceback.
"""

from __future__ import annotations

import json
import sys
import tomllib
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from gaitstack.errors import GaitstackError


def _hide_flag_types() -> None:
    """Help pages show no ``<bool>`` beside flags (``--quiet``, ``--help``, ``--video/--no-video``).

    Typer's rich help prints every option's type, flags included, and has no setting to turn that
    off for flags, whose type says nothing a reader needs. Wrapped here rather than by a custom
    option class because typer builds ``--help`` itself.
    """
    from typer.core import TyperOption

    original = TyperOption.display_type_rich
    if getattr(original, "_gaitstack_hides_flags", False):
        return

    def display_type_rich(self: TyperOption, ctx: Any) -> str | None:
        if self.is_flag or self.is_bool_flag:
            return None
        return original(self, ctx)

    display_type_rich._gaitstack_hides_flags = True  # type: ignore[attr-defined]
    TyperOption.display_type_rich = display_type_rich  # type: ignore[method-assign]


_hide_flag_types()

app = typer.Typer(
    name="gaitstack",
    help="Legged-robot locomotion stacks in MuJoCo, assembled from TOML manifests.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
# piped output (`gaitstack plugins | grep x`) is not cut to rich's default 80 columns
console = Console(width=None if sys.stdout.isatty() else 1000)
err_console = Console(stderr=True, width=None if sys.stderr.isatty() else 1000)

EXIT_USER_ERROR = 2
EXIT_DIVERGED = 3  # the run's simulation blew up (non-finite state or MuJoCo instability)


def parse_overrides(values: list[str] | None) -> dict[str, Any]:
    """``--set KEY=VALUE`` options as an overrides dict (values parsed as TOML, else strings)."""
    overrides: dict[str, Any] = {}
    for item in values or []:
        if "=" not in item:
            raise GaitstackError(
                f"--set expects KEY=VALUE, got '{item}'", where="--set", fix="For example --set task.params.duration=5"
            )
        key, value = item.split("=", 1)
        try:
            overrides[key.strip()] = tomllib.loads(f"v = {value}")["v"]
        except tomllib.TOMLDecodeError:
            overrides[key.strip()] = value  # a bare string
    return overrides


@app.command()
def run(
    manifest: Annotated[Path, typer.Argument(help="manifest TOML file")],
    out: Annotated[Path | None, typer.Option("--out", help="run folder (default runs/<name>-<time>/)")] = None,
    video: Annotated[bool | None, typer.Option("--video/--no-video", help="override run.video")] = None,
    set_: Annotated[
        list[str] | None,
        typer.Option("--set", metavar="KEY=VALUE", help="override a key: --set task.params.duration=5"),
    ] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar")] = False,
    force: Annotated[bool, typer.Option("--force", help="write into an --out folder that holds a run")] = False,
) -> None:
    """Run a manifest and write its run folder."""
    from gaitstack import api

    overrides = parse_overrides(set_)
    if out is not None and (out / "metrics.json").exists() and not force:
        raise GaitstackError(
            f"'{out}' already holds a run (metrics.json)",
            where="--out",
            fix="Choose another folder, or pass --force to overwrite it",
        )
    if video is not None:
        overrides["run.video"] = video
    loaded = api.load_manifest(manifest, overrides)
    from gaitstack.job import is_job

    if is_job(loaded):
        metrics = api.run_job(loaded, out=out, progress=not quiet and sys.stderr.isatty())
        print_job_metrics(metrics)
        return
    stack = api.build(loaded)
    result = stack.run(out, progress=not quiet and sys.stderr.isatty())
    _print_metrics(result.metrics)
    console.print(f"run folder: [bold]{result.run_dir}[/]")
    if result.metrics.get("diverged"):
        err_console.print(
            f"[bold red]error:[/] the simulation diverged: {escape(result.metrics['diverge_reason'])}; "
            "the run failed (metrics.json: diverged = true)",
            highlight=False,
            soft_wrap=True,
        )
        raise typer.Exit(EXIT_DIVERGED)


def print_job_metrics(metrics: dict[str, Any]) -> None:
    """The scalar figures of a long job and where its result folder is."""
    table = Table(title=f"{metrics.get('name', 'job')}", show_header=True)
    table.add_column("metric")
    table.add_column("value", justify="right")
    for key, value in metrics.items():
        if key == "out_dir" or isinstance(value, (dict, list)):
            continue
        table.add_row(key, f"{value:.4g}" if isinstance(value, float) else escape(str(value)))
    console.print(table)
    console.print(f"result folder: [bold]{metrics.get('out_dir')}[/]")


def add_job_command(app_: typer.Typer, command: str, tasks: tuple[str, ...], summary: str) -> None:
    """Add ``gaitstack <command> MANIFEST [--budget N] [--out DIR] [--fresh]`` for job tasks."""

    def job_command(
        manifest: Annotated[Path, typer.Argument(help="manifest TOML file")],
        budget: Annotated[
            int | None,
            typer.Option(
                "--budget", min=1, help="evaluations / samples for a quick run (default: the manifest's full budget)"
            ),
        ] = None,
        out: Annotated[
            Path | None,
            typer.Option("--out", help="result folder (default runs/<name>/); a checkpoint there is resumed"),
        ] = None,
        fresh: Annotated[bool, typer.Option("--fresh", help="ignore a checkpoint and start over")] = False,
        set_: Annotated[
            list[str] | None,
            typer.Option("--set", metavar="KEY=VALUE", help="override a key: --set task.params.budget=50"),
        ] = None,
        quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar")] = False,
    ) -> None:
        from gaitstack import api

        metrics = api.run_job(
            manifest,
            out=out,
            budget=budget,
            resume=not fresh,
            overrides=parse_overrides(set_),
            progress=not quiet,
            expect=tasks,
        )
        print_job_metrics(metrics)

    job_command.__doc__ = summary
    app_.command(command)(job_command)


def _print_metrics(metrics: dict[str, Any]) -> None:
    table = Table(title=f"{metrics.get('name', 'run')}", show_header=True)
    table.add_column("metric")
    table.add_column("value", justify="right")
    for key in ("success", "fell", "fall_reason", "diverged", "duration_s", "distance_m", "realtime_factor"):
        value = metrics.get(key)
        table.add_row(key, f"{value:.3f}" if isinstance(value, float) else escape(str(value)))
    for comp in ("vx", "vy", "yaw_rate"):
        table.add_row(
            f"mean|max abs error {comp}",
            f"{metrics['mean_abs_error'][comp]:.3f} | {metrics['max_abs_error'][comp]:.3f}",
        )
    console.print(table)


@app.command()
def validate(
    manifest: Annotated[Path, typer.Argument(help="manifest TOML file")],
    set_: Annotated[
        list[str] | None, typer.Option("--set", metavar="KEY=VALUE", help="override a key, as for `run`")
    ] = None,
    build: Annotated[
        bool, typer.Option("--build/--no-build", help="also build the world and reset the components")
    ] = True,
) -> None:
    """Validate a manifest without running it: both phases, then (unless --no-build) the world built
    and the controller and task reset, so that what `run` would refuse is refused here."""
    from gaitstack import api
    from gaitstack.job import is_job

    loaded = api.load_manifest(manifest, parse_overrides(set_))
    built = ""
    if build and not is_job(loaded):
        api.build(loaded).check()
        built = "; built: world compiled, controller and task reset"
    console.print(
        f"[green]valid[/]: {manifest} (robot {loaded.robot.spec.name}, controller {loaded.controller.spec.name}, "
        f"task {loaded.task.spec.name}, terrain {[t.spec.name for t in loaded.terrains]}{built})"
    )


@app.command()
def plugins(as_json: Annotated[bool, typer.Option("--json", help="machine-readable output")] = False) -> None:
    """List plugins: name, distribution, version, status and hooks."""
    from gaitstack.plugin_manager import get_plugin_manager

    infos = get_plugin_manager().plugins()
    if as_json:
        typer.echo(json.dumps([i.as_dict() for i in infos], indent=2))
        return
    table = Table(title="gaitstack plugins")
    for col in ("name", "distribution", "version", "status", "hooks / error"):
        table.add_column(col)
    for info in infos:
        status = {"loaded": "[green]loaded[/]", "failed": "[red]failed[/]"}.get(info.status, info.status)
        table.add_row(info.name, info.distribution, info.version, status, escape(info.error or ", ".join(info.hooks)))
    console.print(table)


@app.command()
def components(
    kind: Annotated[
        str | None,
        typer.Argument(
            help="robots, terrains, controllers, tasks, gaits, planners, followers, "
            "retargeters, reward_terms, reward_machines, optimizers, sensors, perceptors, schedulers or localizers"
        ),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable output")] = False,
) -> None:
    """List registered components with their providers and parameters."""
    from gaitstack.registry import KINDS, get_registry, kind_plural

    registry = get_registry()
    kinds = [kind_plural(kind)] if kind else list(KINDS)
    listing: dict[str, list[dict[str, Any]]] = {}
    for k in kinds:
        listing[k] = []
        for name, spec in sorted(registry.specs(k).items()):
            params = []
            for pname, field in spec.params.model_fields.items():
                default = "required" if field.is_required() else repr(field.get_default(call_default_factory=True))
                params.append(
                    {
                        "name": pname,
                        "type": _type_name(field.annotation),
                        "default": default,
                        "description": field.description or "",
                    }
                )
            listing[k].append({"name": name, "provider": spec.provider, "summary": spec.summary, "params": params})
    if as_json:
        typer.echo(json.dumps(listing, indent=2))
        return
    for k, items in listing.items():
        table = Table(title=k, show_lines=True)
        for col in ("name", "provider", "summary / parameters"):
            table.add_column(col)
        for item in items:
            lines = [escape(item["summary"])] + [
                f"  [cyan]{p['name']}[/] ({escape(p['type'])}, {escape(p['default'])}): {escape(p['description'])}"
                for p in item["params"]
            ]
            table.add_row(item["name"], item["provider"], "\n".join(lines))
        console.print(table)


def _type_name(annotation: Any) -> str:
    import typing

    if typing.get_origin(annotation) is not None:
        return str(annotation).replace("typing.", "")
    return getattr(annotation, "__name__", None) or str(annotation).replace("typing.", "")


@app.command()
def schema(
    out: Annotated[Path | None, typer.Option("--out", help="write to this file instead of stdout")] = None,
) -> None:
    """Print the JSON Schema of manifests for the installed plugins."""
    from gaitstack.manifest import manifest_json_schema

    text = json.dumps(manifest_json_schema(), indent=2)
    if out is None:
        typer.echo(text)
    else:
        out.write_text(text + "\n")
        console.print(f"schema written to {out}")


_PLUGIN_COMMANDS_ADDED: set[str] = set()


def _add_plugin_commands() -> None:
    from gaitstack.plugin_manager import get_plugin_manager

    manager = get_plugin_manager()
    for impl in manager.hook.gaitstack_cli.get_hookimpls():
        if impl.plugin_name in _PLUGIN_COMMANDS_ADDED:
            continue
        _PLUGIN_COMMANDS_ADDED.add(impl.plugin_name)
        try:
            impl.function(app=app)
        except Exception as exc:  # a plugin's broken CLI hook must not break the CLI
            manager.mark_failed(impl.plugin_name, exc)


def _version(value: bool) -> None:
    if value:
        from gaitstack import __version__

        typer.echo(f"gaitstack {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="print the version and exit")
    ] = False,
) -> None:
    """Legged-robot locomotion stacks in MuJoCo, assembled from TOML manifests."""


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``gaitstack`` script; returns the exit code."""
    from gaitstack import run_folder

    run_folder.COMMAND_LINE = ["gaitstack", *(sys.argv[1:] if argv is None else argv)]
    try:
        _add_plugin_commands()
        from gaitstack.plugin_manager import get_plugin_manager

        for warning in get_plugin_manager().warnings:
            err_console.print(f"[bold yellow]warning:[/] {escape(warning)}", highlight=False, soft_wrap=True)
        rc = app(args=argv, standalone_mode=False)  # click returns a typer.Exit's code here
        if isinstance(rc, int) and rc:
            return rc
    except GaitstackError as exc:
        err_console.print(f"[bold red]error:[/] {escape(exc.message)}", highlight=False, soft_wrap=True)
        return EXIT_USER_ERROR
    except typer.Exit as exc:
        return exc.exit_code
    except KeyboardInterrupt:
        err_console.print("interrupted")
        return 130
    except typer.Abort:
        return 1
    except typer.TyperException as exc:  # usage errors: typer's own (click-derived) exceptions
        show = getattr(exc, "show", None)
        if show is not None:
            show()
        return int(getattr(exc, "exit_code", EXIT_USER_ERROR))
    return 0


def _script() -> None:
    sys.exit(main())


if __name__ == "__main__":
    _script()
