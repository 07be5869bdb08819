"""Pydantic validation errors as the project's one-paragraph errors.

A plugin that validates its own input (a nested table, a file it reads) turns pydantic's error into
a :class:`~gaitstack.errors.GaitstackError` that says where (``task.params.env.kp``), what, and
for an unknown key the valid keys and the nearest one::

    try:
        params = MyParams.model_validate(raw)
    except ValidationError as exc:
        raise gaitstack.params_error(exc, "task.params.env", MyParams) from None
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ValidationError

from gaitstack.errors import GaitstackError, ManifestError


def _location(loc: tuple) -> str:
    return ".".join(str(p) for p in loc)


def submodel(model: type[BaseModel], loc: tuple) -> type[BaseModel] | None:
    """The pydantic model at path ``loc`` inside ``model`` (list indices skipped), or None."""
    current: Any = model
    for part in loc:
        if isinstance(part, int):
            continue
        if not (isinstance(current, type) and issubclass(current, BaseModel)) or part not in current.model_fields:
            return None
        annotation = current.model_fields[part].annotation
        args = getattr(annotation, "__args__", ())
        candidates = [annotation, *args]
        current = next((c for c in candidates if isinstance(c, type) and issubclass(c, BaseModel)), None)
        if current is None:
            return None
    return current if isinstance(current, type) and issubclass(current, BaseModel) else None


def params_error(
    exc: ValidationError,
    prefix: str,
    model: type[BaseModel],
    source: str = "",
    error_type: type[GaitstackError] = ManifestError,
) -> GaitstackError:
    """The first error of ``exc`` (raised validating ``model`` at manifest path ``prefix``; ``source``
    the file, if any) as a GaitstackError: where / what / valid keys / nearest match."""
    err = exc.errors()[0]
    loc = tuple(err["loc"])
    where = _location((prefix, *loc) if prefix else loc) if loc or prefix else "manifest"
    where = f"{source}: {where}" if source else where
    kind = err["type"]
    if kind == "extra_forbidden":
        key = str(loc[-1])
        parent = submodel(model, loc[:-1])
        fields = list(parent.model_fields) if parent is not None else None
        return error_type(
            f"unknown key {key!r}", where=where, choices=fields, got=key, fix="Remove it or correct its spelling"
        )
    if kind == "missing":
        return error_type(f"required key {str(loc[-1])!r} is missing", where=where)
    got = err.get("input")
    msg = str(err["msg"]).removeprefix("Value error, ")
    if kind == "value_error" and isinstance(got, dict):  # a rule across the table's keys: the message says it
        return error_type(msg, where=where)
    shown = repr(got) if not isinstance(got, dict) else "a table"
    return error_type(f"{msg} (got {shown})", where=where)
