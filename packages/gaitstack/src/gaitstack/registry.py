"""The registry: every registered component by kind and name, with clear errors.

Names are checked when a kind is first collected: an invalid name or a name registered twice is a
:class:`~gaitstack.errors.RegistryError` naming the providing distributions. Lookups of unknown names
list what exists and the nearest match.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from gaitstack.errors import RegistryError
from gaitstack.plugin_manager import PluginManager, get_plugin_manager
from gaitstack.specs import NAME_PATTERN, SPEC_TYPES

KINDS: tuple[str, ...] = tuple(SPEC_TYPES)
"""Registered kinds, plural (``"controllers"``); the singular is ``spec_type.kind``."""


def kind_plural(kind: str) -> str:
    """Accept ``"controller"`` or ``"controllers"``; return the plural, or raise with choices."""
    if kind in SPEC_TYPES:
        return kind
    for plural, spec_type in SPEC_TYPES.items():
        if spec_type.kind == kind:
            return plural
    raise RegistryError(
        f"unknown component kind '{kind}'",
        choices=KINDS,
        got=kind,
        fix="Run 'gaitstack components' to list every kind",
    )


class Registry:
    """Component specs by kind, collected lazily from the plugin manager."""

    def __init__(self, manager: PluginManager | None = None) -> None:
        self._manager = manager
        self._cache: dict[str, tuple[int, dict[str, Any]]] = {}

    @property
    def manager(self) -> PluginManager:
        return self._manager if self._manager is not None else get_plugin_manager()

    def specs(self, kind: str) -> dict[str, Any]:
        """All specs of one kind by name (provider filled in)."""
        plural = kind_plural(kind)
        manager = self.manager
        manager.load()
        cached = self._cache.get(plural)
        if cached is not None and cached[0] == manager.generation:
            return cached[1]
        spec_type = SPEC_TYPES[plural]
        found: dict[str, Any] = {}
        for plugin, dist, records in manager.hook_results(f"gaitstack_{plural}"):
            for record in records:
                if not isinstance(record, spec_type):
                    raise RegistryError(
                        f"plugin '{plugin}' yielded {type(record).__name__} from gaitstack_{plural}()",
                        where=f"gaitstack_{plural}",
                        provider=dist,
                        fix=f"Yield gaitstack.{spec_type.__name__} records from that hook",
                    )
                if not isinstance(record.name, str) or not NAME_PATTERN.match(record.name):
                    raise RegistryError(
                        f"invalid {spec_type.kind} name {record.name!r}",
                        where=f"gaitstack_{plural}",
                        provider=dist,
                        fix="Names are lower-case letters and digits joined by single dashes or underscores, like 'pd-hold'",
                    )
                if record.name in found:
                    raise RegistryError(
                        f"{spec_type.kind} '{record.name}' is registered twice: by "
                        f"{found[record.name].provider} and by {dist}",
                        where=f"gaitstack_{plural}",
                        fix="Uninstall one of them, or disable one with GAITSTACK_DISABLE_PLUGINS",
                    )
                found[record.name] = _with_provider(record, dist)
        self._cache[plural] = (manager.generation, found)
        return found

    def get(self, kind: str, name: str, where: str | None = None) -> Any:
        """The spec registered as ``name`` of ``kind``, or a RegistryError with the nearest match."""
        specs = self.specs(kind)
        if name in specs:
            return specs[name]
        plural = kind_plural(kind)
        singular = SPEC_TYPES[plural].kind
        raise RegistryError(
            f"unknown {singular} {name!r}",
            where=where,
            choices=specs,
            got=name,
            fix=self._cause(plural, name)
            or f"Run 'gaitstack components {plural}' to list them, or install the plugin that provides it",
        )

    def _cause(self, kind: str, name: str) -> str | None:
        """Why a name may be missing: its first-party package is absent, disabled or broken, or some
        plugin failed to load (which may be the one that provides it)."""
        from gaitstack.first_party import first_party_provider

        infos = {i.distribution: i for i in self.manager.plugins()}
        failed = [i for i in self.manager.plugins() if i.status == "failed"]
        dist = first_party_provider(kind, name) if kind != "reward_terms" else None
        if dist is not None:
            info = infos.get(dist)
            if info is None:
                return (
                    f"'{name}' is provided by {dist}, which is not installed: `uv add {dist}` (or `pip install {dist}`)"
                )
            if info.status == "disabled":
                return f"'{name}' is provided by {dist}, which is installed but disabled (GAITSTACK_DISABLE_PLUGINS / GAITSTACK_LOAD_PLUGINS)"
            if info.status == "failed":
                return f"'{name}' is provided by {dist}, whose plugin failed to load: {info.error}"
        if failed:
            listed = "; ".join(f"{i.name}: {i.error}" for i in failed)
            return (
                f"Plugins that failed to load, one of which may provide it: {listed}. "
                f"Fix or uninstall them; `gaitstack plugins` lists every plugin"
            )
        return None

    def providers(self) -> dict[str, dict[str, str]]:
        """``{kind: {name: distribution}}`` for every kind."""
        return {kind: {n: s.provider for n, s in self.specs(kind).items()} for kind in KINDS}


def _with_provider(record: Any, dist: str) -> Any:
    return dataclasses.replace(record, provider=dist)


_REGISTRY: Registry | None = None


def get_registry() -> Registry:
    """The process-wide registry over :func:`~gaitstack.plugin_manager.get_plugin_manager`."""
    global _REGISTRY
    if _REGISTRY is None:
        _REGISTRY = Registry()
    return _REGISTRY


def reset_registry() -> None:
    """Forget the process-wide registry and its caches (with :func:`reset_plugin_manager`)."""
    global _REGISTRY
    _REGISTRY = None
