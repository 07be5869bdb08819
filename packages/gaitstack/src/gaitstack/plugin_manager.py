"""The plugin manager: finds ``gaitstack`` entry points, loads them on first use, survives broken ones.

Environment variables (comma-separated entry-point or distribution names):

``GAITSTACK_LOAD_PLUGINS``
    Load only these plugins (the orchestrator's own built-ins always load). Empty string: built-ins only.
``GAITSTACK_DISABLE_PLUGINS``
    Never load these plugins (``builtins`` may be named here too).

A plugin that fails to import, or whose registration hook raises, is recorded with its error and
listed as ``failed`` by ``gaitstack plugins``; everything else keeps working.
"""

from __future__ import annotations

import contextlib
import os
import traceback
from collections.abc import Iterator
from dataclasses import dataclass, field
from importlib import metadata
from types import ModuleType
from typing import Any

import pluggy

from gaitstack import hookspecs

ENTRY_POINT_GROUP = "gaitstack"
BUILTIN_PLUGIN = "builtins"
HOST_DISTRIBUTION = "gaitstack"


@dataclass
class PluginInfo:
    """What ``gaitstack plugins`` reports about one plugin."""

    name: str
    distribution: str
    version: str
    status: str  # "loaded" | "failed" | "disabled"
    error: str | None = None
    hooks: list[str] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "distribution": self.distribution,
            "version": self.version,
            "status": self.status,
            "error": self.error,
            "hooks": list(self.hooks),
        }


def _env_names(variable: str) -> set[str] | None:
    raw = os.environ.get(variable)
    if raw is None:
        return None
    return {part.strip() for part in raw.split(",") if part.strip()}


class PluginManager:
    """pluggy's manager plus lazy entry-point loading, failure records and provider lookup."""

    def __init__(self) -> None:
        self._pm = pluggy.PluginManager(hookspecs.PROJECT)
        self._pm.add_hookspecs(hookspecs)
        self._loaded = False
        self._infos: dict[str, PluginInfo] = {}
        self._providers: dict[str, str] = {}  # plugin name -> distribution
        self._generation = 0  # bumped on every (un)registration; the registry's cache key
        self.warnings: list[str] = []  # e.g. names in GAITSTACK_DISABLE_PLUGINS that match no plugin

    # -- loading -------------------------------------------------------------------------------
    @property
    def hook(self) -> Any:
        self.load()
        return self._pm.hook

    @property
    def generation(self) -> int:
        return self._generation

    def load(self) -> None:
        """Load the entry points once (called on first use, not at ``import gaitstack``)."""
        if self._loaded:
            return
        self._loaded = True
        only = _env_names("GAITSTACK_LOAD_PLUGINS")
        disabled = _env_names("GAITSTACK_DISABLE_PLUGINS") or set()
        seen: set[tuple[str, str]] = set()
        known: set[str] = set()
        for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
            if ep.dist is not None:
                known |= {ep.name, ep.dist.name, f"{ep.dist.name}:{ep.name}"}
            else:
                known.add(ep.name)
            dist = ep.dist.name if ep.dist is not None else "unknown"
            version = ep.dist.version if ep.dist is not None else "?"
            if (dist, ep.name) in seen:  # the same distribution visible twice on sys.path
                continue
            seen.add((dist, ep.name))
            name = ep.name if dist == HOST_DISTRIBUTION else f"{dist}:{ep.name}"
            is_builtin = dist == HOST_DISTRIBUTION and ep.name == BUILTIN_PLUGIN
            selected = is_builtin or only is None or bool({ep.name, dist, name} & only)
            if not selected or {ep.name, dist, name} & disabled:
                self._infos[name] = PluginInfo(name, dist, version, "disabled")
                continue
            try:
                module = ep.load()
            except Exception as exc:  # a broken plugin is reported, never fatal
                self._infos[name] = PluginInfo(name, dist, version, "failed", error=_one_line(exc))
                continue
            self._register(module, name, dist, version)
        from gaitstack.errors import nearest

        for variable, names in (("GAITSTACK_DISABLE_PLUGINS", disabled), ("GAITSTACK_LOAD_PLUGINS", only or set())):
            for unknown in sorted(names - known):
                hint = nearest(unknown, known)
                self.warnings.append(
                    f"{variable} names '{unknown}', which is no installed plugin"
                    + (f" (did you mean '{hint}'?)" if hint else "")
                )

    def _register(self, plugin: Any, name: str, dist: str, version: str) -> None:
        try:
            self._pm.register(plugin, name=name)
        except Exception as exc:  # invalid hookimpl signatures and the like
            self._infos[name] = PluginInfo(name, dist, version, "failed", error=_one_line(exc))
            return
        unknown = self.pending_hooks(name)
        if unknown:  # a misspelt hook would otherwise be silently never called (pluggy's check_pending)
            self._pm.unregister(plugin, name=name)
            known = sorted(n for n in dir(hookspecs) if n.startswith("gaitstack_"))
            from gaitstack.errors import nearest

            parts = []
            for hook in unknown:
                hint = nearest(hook, known)
                parts.append(f"'{hook}'" + (f" (did you mean '{hint}'?)" if hint else ""))
            self._infos[name] = PluginInfo(
                name,
                dist,
                version,
                "failed",
                error=f"unknown hook {', '.join(parts)}: no such gaitstack hook; hooks are {', '.join(known)}",
            )
            return
        hooks = sorted(impl.name for impl in self._pm.get_hookcallers(plugin) or [])
        self._infos[name] = PluginInfo(name, dist, version, "loaded", hooks=hooks)
        self._providers[name] = dist
        self._generation += 1

    def pending_hooks(self, name: str | None = None) -> list[str]:
        """Hook implementations that match no hook specification (of plugin ``name``, or of any):
        pluggy's ``check_pending``, as a list instead of an exception."""
        out = []
        for hook_name, caller in vars(self._pm.hook).items():
            if not isinstance(caller, pluggy.HookCaller) or caller.spec is not None:
                continue
            if any(
                (name is None or impl.plugin_name == name) and not impl.optionalhook for impl in caller.get_hookimpls()
            ):
                out.append(hook_name)
        return sorted(out)

    def check_pending(self) -> None:
        """Raise (pluggy's PluginValidationError) if any registered plugin implements an unknown hook."""
        self.load()
        self._pm.check_pending()

    # -- for tests and embedding ----------------------------------------------------------------
    def register(self, plugin: ModuleType | object, name: str, distribution: str = "local") -> str:
        """Register an in-process plugin (a module or an object with hookimpls); returns its name."""
        self.load()
        if name in self._infos and self._infos[name].status == "loaded":
            raise ValueError(f"a plugin named {name!r} is already registered")
        self._register(plugin, name, distribution, "0")
        if self._infos[name].status == "failed":
            raise ValueError(f"plugin {name!r} could not be registered: {self._infos[name].error}")
        return name

    def unregister(self, name: str) -> None:
        """Remove a plugin registered with :meth:`register` (or any loaded one)."""
        plugin = self._pm.get_plugin(name)
        if plugin is not None:
            self._pm.unregister(plugin, name=name)
        self._infos.pop(name, None)
        self._providers.pop(name, None)
        self._generation += 1

    @contextlib.contextmanager
    def registered(self, plugin: ModuleType | object, name: str, distribution: str = "local") -> Iterator[str]:
        """Register ``plugin`` for the duration of a ``with`` block (tests use it); always unregisters."""
        self.register(plugin, name, distribution)
        try:
            yield name
        finally:
            self.unregister(name)

    def mark_failed(self, name: str, error: BaseException) -> None:
        """Record that a loaded plugin's hook raised; the registry skips its records."""
        info = self._infos.get(name)
        if info is not None:
            info.status = "failed"
            info.error = _one_line(error)

    # -- queries ---------------------------------------------------------------------------------
    def plugins(self) -> list[PluginInfo]:
        self.load()
        return sorted(self._infos.values(), key=lambda info: (info.name != BUILTIN_PLUGIN, info.name))

    def hook_results(self, hook_name: str) -> list[tuple[str, str, list[Any]]]:
        """Call one registration hook plugin by plugin: ``[(plugin, distribution, records)]``.

        A plugin whose hook raises is marked failed and skipped.
        """
        self.load()
        caller = getattr(self._pm.hook, hook_name)
        results = []
        for impl in reversed(caller.get_hookimpls()):  # registration order
            try:
                out = impl.function()
                records = list(out) if out is not None else []
            except Exception as exc:
                self.mark_failed(impl.plugin_name, exc)
                continue
            if self._infos.get(impl.plugin_name, None) is not None and (
                self._infos[impl.plugin_name].status == "failed"
            ):
                continue
            results.append((impl.plugin_name, self._providers.get(impl.plugin_name, "local"), records))
        return results


def _one_line(exc: BaseException) -> str:
    frames = traceback.extract_tb(exc.__traceback__)
    where = f" ({frames[-1].filename}:{frames[-1].lineno})" if frames else ""
    return f"{type(exc).__name__}: {exc}{where}"


_MANAGER: PluginManager | None = None


def get_plugin_manager() -> PluginManager:
    """The process-wide plugin manager (created on first call, entry points loaded on first use)."""
    global _MANAGER
    if _MANAGER is None:
        _MANAGER = PluginManager()
    return _MANAGER


def reset_plugin_manager() -> None:
    """Forget the process-wide manager (tests that change the environment variables use it)."""
    global _MANAGER
    _MANAGER = None
    from gaitstack import registry  # its cache belongs to the manager forgotten here

    registry.reset_registry()
