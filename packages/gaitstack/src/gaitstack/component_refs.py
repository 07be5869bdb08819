"""A registered component named inside another component's params, resolved in manifest phase 2.

A plugin's ``Params`` model declares the reference with the kind it names::

    from gaitstack import ComponentRef, Params, component_ref
    from pydantic import Field

    class EvolveParams(Params):
        optimizer: component_ref("optimizers") = Field(default_factory=lambda: ComponentRef.of("ga"))

A manifest writes it as a table, ``optimizer = { name = "cma-es", params = { sigma0 = 0.3 } }``,
or, with no params, as the bare name, ``optimizer = "cma-es"``. Phase 2 of manifest validation
(:func:`resolve_component_refs`) walks every validated params model, at any depth (nested models,
lists, dicts), looks each reference up in the registry and validates its params against that
component's own model: a misspelt name or a bad parameter fails ``gaitstack validate`` with the
nearest name, before anything runs. The resolved reference carries its spec and validated params;
the plugin builds it with :meth:`ComponentRef.build` instead of looking it up by hand.

Outside a manifest (a plugin building params in Python), :meth:`ComponentRef.resolve` does the
same on first use. ``gaitstack schema`` lists the registered names of the kind for each reference.
"""

from __future__ import annotations

from functools import cache
from typing import Any, ClassVar

from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationError, model_validator

from gaitstack.errors import GaitstackError


class ComponentRef(BaseModel):
    """``{name, params}`` of a registered component of ``kind`` (see the module docstring)."""

    model_config = ConfigDict(extra="forbid")
    kind: ClassVar[str] = ""

    name: str = Field(..., description="registered component name")
    params: dict[str, Any] = Field(default_factory=dict, description="the component's parameters")
    _spec: Any = PrivateAttr(default=None)
    _params: Any = PrivateAttr(default=None)

    @model_validator(mode="before")
    @classmethod
    def _bare_name(cls, value: Any) -> Any:
        return {"name": value} if isinstance(value, str) else value

    @classmethod
    def of(cls, name: str, **params: Any) -> ComponentRef:
        """A reference written in code (defaults): ``ComponentRef.of("ga", population=32)``."""
        return cls(name=name, params=params)

    def resolve(self, where: str = "", defaults: dict[str, Any] | None = None, registry=None) -> ComponentRef:
        """Look the component up and validate its params (``defaults`` fill unset keys); errors name
        ``where`` (e.g. ``task.params.optimizer``). Returns self, resolved."""
        from gaitstack.params_errors import params_error
        from gaitstack.registry import get_registry

        if not self.kind:
            raise TypeError("use component_ref(kind) as the field type: a bare ComponentRef names no kind")
        registry = registry or get_registry()
        spec = registry.get(self.kind, self.name, where=f"{where}.name" if where else "name")
        try:
            params = spec.params.model_validate({**(defaults or {}), **self.params})
        except ValidationError as exc:
            raise params_error(exc, f"{where}.params" if where else "params", spec.params) from None
        self._spec, self._params = spec, params
        return self

    @property
    def spec(self) -> Any:
        """The registered spec (resolving on first use)."""
        if self._spec is None:
            self.resolve()
        return self._spec

    @property
    def validated_params(self) -> Any:
        """The component's validated ``Params`` instance (resolving on first use)."""
        if self._params is None:
            self.resolve()
        return self._params

    def build(self, *args: Any, **kwargs: Any) -> Any:
        """``spec.factory(validated_params, *args, **kwargs)``: the component itself."""
        return self.spec.factory(self.validated_params, *args, **kwargs)


class _KindRef(ComponentRef):
    """Base of the per-kind reference types: the JSON Schema lists the kind's registered names."""

    @classmethod
    def __get_pydantic_json_schema__(cls, core_schema, handler):
        schema = handler.resolve_ref_schema(handler(core_schema))
        try:
            from gaitstack.registry import get_registry

            names = sorted(get_registry().specs(cls.kind))
        except GaitstackError:
            names = []
        table = dict(schema)
        bare: dict = {"type": "string"}
        if names:
            table.setdefault("properties", {}).setdefault("name", {})["enum"] = names
            bare["enum"] = names
        schema.clear()
        schema.update(
            {
                "anyOf": [bare, table],
                "x-gaitstack-kind": cls.kind,
                "description": f"a registered {cls.kind[:-1].replace('_', ' ')}: its name, or {{name, params}}",
            }
        )
        return schema


@cache
def component_ref(kind: str) -> type[ComponentRef]:
    """The reference type for one kind (``"optimizers"``, ``"terrains"``, ...): a ComponentRef
    subclass named ``<Kind>Ref`` whose JSON Schema lists the registered names of that kind."""
    from gaitstack.registry import kind_plural

    plural = kind_plural(kind)
    name = "".join(p.capitalize() for p in plural[:-1].split("_")) + "Ref"
    return type(name, (_KindRef,), {"kind": plural, "__module__": __name__, "__qualname__": name})


def iter_component_refs(value: Any, where: str):
    """Every ComponentRef inside ``value`` (a params model, list, tuple or dict, at any depth), with
    its manifest path."""
    if isinstance(value, ComponentRef):
        yield value, where
        return
    if isinstance(value, BaseModel):
        for name in type(value).model_fields:
            yield from iter_component_refs(getattr(value, name), f"{where}.{name}")
    elif isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            yield from iter_component_refs(item, f"{where}[{i}]")
    elif isinstance(value, dict):
        for key, item in value.items():
            yield from iter_component_refs(item, f"{where}.{key}")


def resolve_component_refs(params: Any, where: str, registry=None) -> None:
    """Resolve every reference inside a validated params model (manifest phase 2). A reference's
    own params may hold references too: those are resolved after it, as deep as they go."""
    for ref, path in iter_component_refs(params, where):
        ref.resolve(path, registry=registry)
        resolve_component_refs(ref.validated_params, f"{path}.params", registry)
