"""User-facing errors in one shape: where, what, what exists, nearest match, provider, fix.

Every mistake a user can make in a manifest, a robot file or on the command line raises a
:class:`GaitstackError`. The CLI prints its message as one paragraph and exits with code 2; it never
shows a traceback for these. Bugs in gaitstack itself stay ordinary exceptions.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable


def nearest(name: str, choices: Iterable[str], cutoff: float = 0.5) -> str | None:
    """The closest entry of ``choices`` to ``name`` (difflib ratio), or None below ``cutoff``."""
    matches = difflib.get_close_matches(str(name), list(choices), n=1, cutoff=cutoff)
    return matches[0] if matches else None


class GaitstackError(Exception):
    """A user's mistake, described so they can fix it without reading code.

    Parameters
    ----------
    what:
        What is wrong, one sentence.
    where:
        Where it is: a manifest path like ``controller.params.horizon``, a file name, a CLI option.
    choices:
        What exists (valid names, keys); listed, and used to suggest the nearest match to ``got``.
    got:
        The value the user gave, for the nearest-match suggestion.
    provider:
        Which distribution provides the thing in question, when known.
    fix:
        What to do about it.
    """

    def __init__(
        self,
        what: str,
        *,
        where: str | None = None,
        choices: Iterable[str] | None = None,
        got: str | None = None,
        provider: str | None = None,
        fix: str | None = None,
    ) -> None:
        self.what = re.sub(r"\s*\n\s*", " ", what.strip())  # one paragraph, also for MuJoCo's multi-line errors
        self.where = where
        self.choices = sorted(set(choices)) if choices is not None else None
        self.got = got
        self.provider = provider
        self.fix = fix
        super().__init__(self.message)

    @property
    def suggestion(self) -> str | None:
        if self.choices is None or self.got is None:
            return None
        return nearest(self.got, self.choices)

    @property
    def message(self) -> str:
        parts = []
        head = f"{self.where}: {self.what}" if self.where else self.what
        parts.append(head.rstrip(".") + ".")
        if self.choices is not None:
            shown = ", ".join(self.choices[:25]) if self.choices else "(none)"
            more = f" and {len(self.choices) - 25} more" if len(self.choices) > 25 else ""
            parts.append(f"Valid choices: {shown}{more}.")
        suggestion = self.suggestion
        if suggestion is not None:
            parts.append(f"Did you mean '{suggestion}'?")
        if self.provider:
            parts.append(f"Provided by: {self.provider}.")
        if self.fix:
            parts.append(self.fix.rstrip(".") + ".")
        return " ".join(parts)


class ManifestError(GaitstackError):
    """A manifest that cannot be read or does not validate."""


class RegistryError(GaitstackError):
    """An unknown, duplicate or invalid component name."""


class RobotModelError(GaitstackError):
    """A robot folder whose MJCF or robot.toml is broken."""
