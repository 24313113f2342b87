"""What a schema (a frozen dataclass) accepts, and where in a file a value came from.

* :func:`describe`: the words of an error message for an annotation ("a finite number > 0 [kg]"),
  ranges from the field's :class:`~eco_sim.config.bounds.Bounds`;
* locations (``_Loc``): file, line and folder of a value, followed through overlays and overrides;
* introspection: the fields of a schema, unknown-key errors with "did you mean",
  :func:`reachable_dataclasses`, :func:`schema_keys` (for ``--set`` help and the docs).

Names with a leading underscore are shared inside ``eco_sim.config`` only.
"""

from __future__ import annotations

import dataclasses
import difflib
import enum
import re
import types
import typing
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal, Union

from eco_sim.config.bounds import Bounds
from eco_sim.config.yaml_source import SourcedDict, SourcedList
from eco_sim.errors import ConfigError

__all__ = ["EXTENDS", "InvalidField", "MISSING", "describe", "reachable_dataclasses", "schema_keys"]


class InvalidField(ValueError):
    """Raised by a schema's ``__post_init__`` to reject one of its fields.

    ``field`` is the dotted path relative to the dataclass (``"points[2][0]"``, ``"max_gear"``); the
    loader prefixes the path of the dataclass and adds the file.
    """

    def __init__(self, field: str, value: object, expected: str):
        self.field = field
        self.value = value
        self.expected = expected
        super().__init__(f"field '{field}': got {value!r}, expected {expected}")


EXTENDS = "extends"
"""Key that makes a mapping start from another file of the same schema and change some keys."""


@dataclasses.dataclass(frozen=True)
class _Loc:
    file: str
    line: int | None
    base_dir: Path
    chain: tuple[str, ...] = ()    # files being resolved, to stop reference cycles

    def label(self) -> str:
        return f"{self.file}:{self.line}" if self.line else self.file


def _child_loc(container: Any, key: Any, parent: _Loc) -> _Loc:
    if isinstance(container, SourcedDict):
        origin = container.origins.get(key)
        if origin is not None:
            return _Loc(origin[0], None, origin[1], parent.chain)
        return _Loc(container.file, container.lines.get(key, container.line),
                    container.base_dir, parent.chain)
    if isinstance(container, SourcedList):
        origin = container.origins.get(key)
        if origin is not None:
            return _Loc(origin[0], None, origin[1], parent.chain)
        line = container.lines[key] if key < len(container.lines) else None
        return _Loc(container.file, line or container.line, container.base_dir, parent.chain)
    return parent


def _node_loc(node: Any, parent: _Loc) -> _Loc:
    if isinstance(node, (SourcedDict, SourcedList)):
        return _Loc(node.file, node.line, node.base_dir, parent.chain)
    return parent


def _loc_at(node: Any, field_path: str, loc: _Loc) -> _Loc:
    """Location of the deepest part of ``field_path`` (``"a.b[2][0]"``) that exists in ``node``."""
    for part in re.findall(r"[^.\[\]/]+|\[\d+\]", field_path or ""):
        key: Any = int(part[1:-1]) if part.startswith("[") else part
        if isinstance(node, Mapping) and key in node:
            loc = _child_loc(node, key, loc)
            node = node[key]
        elif isinstance(node, list) and isinstance(key, int) and key < len(node):
            loc = _child_loc(node, key, loc)
            node = node[key]
        else:
            break
    return loc


def _join(path: str, key: Any) -> str:
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{key}" if path else str(key)


class _Shown:
    """A value as it appears in a message: long containers are shortened."""

    def __init__(self, value: Any, limit: int = 100):
        text = repr(value)
        self.text = text if len(text) <= limit else text[: limit - 5] + " ...]"

    def __repr__(self) -> str:
        return self.text


class _MissingType:
    def __repr__(self) -> str:
        return "nothing (the key is missing)"


MISSING = _MissingType()


def _shown(value: Any) -> Any:
    if isinstance(value, (Mapping, list, tuple)) and len(repr(value)) > 100:
        return _Shown(value)
    return value


def _unit_text(meta: Mapping[str, Any]) -> str:
    unit = meta.get("unit")
    return f" [{unit}]" if unit and unit not in ("-", "1") else ""


def describe(tp: Any, meta: Mapping[str, Any] | None = None) -> str:
    """Human description of what an annotation accepts, with range and unit from ``meta``."""
    meta = meta or {}
    bounds = Bounds.of(meta)
    rng = bounds.text() if bounds is not None else ""
    unit = _unit_text(meta)
    origin = typing.get_origin(tp)
    if tp is Any:
        return "any value"
    if origin is Union or origin is types.UnionType:
        args = typing.get_args(tp)
        parts = [describe(a, meta) for a in args if a is not type(None)]
        text = " or ".join(parts)
        return text + (" or null" if type(None) in args else "")
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in typing.get_args(tp))
    if dataclasses.is_dataclass(tp):
        return f"a mapping of {tp.__name__} keys, or the relative path of a file holding one"
    if tp is float:
        return "a finite number" + (f" {rng}" if rng else "") + unit
    if tp is int:
        return "an integer" + (f" {rng}" if rng else "") + unit
    if tp is bool:
        return "true or false"
    if tp is str:
        return "a string"
    if isinstance(tp, type) and issubclass(tp, Path):
        return "the relative path of an existing file"
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        return "one of " + ", ".join(repr(m.value) for m in tp)
    if origin in (tuple, list, Sequence) or tp in (tuple, list):
        args = typing.get_args(tp)
        if origin is tuple and args and (len(args) != 2 or args[1] is not Ellipsis):
            return f"a list of {len(args)} items (" + ", ".join(describe(a, meta) for a in args) + ")"
        item = args[0] if args else Any
        return f"a list of ({describe(item, meta)})"
    if origin in (dict, Mapping) or tp is dict:
        args = typing.get_args(tp)
        return f"a mapping of string keys to ({describe(args[1] if args else Any, meta)})"
    return getattr(tp, "__name__", repr(tp))


_HINTS: dict[type, dict[str, Any]] = {}


def _hints(cls: type) -> dict[str, Any]:
    hints = _HINTS.get(cls)
    if hints is None:
        hints = typing.get_type_hints(cls)
        _HINTS[cls] = hints
    return hints


def _init_fields(cls: type) -> list[dataclasses.Field]:
    return [f for f in dataclasses.fields(cls) if f.init]


def _is_required(f: dataclasses.Field) -> bool:
    return f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING


def _allowed_keys_text(cls: type) -> str:
    return ", ".join(f.name for f in _init_fields(cls))


def _unknown_key_error(cls: type, key: Any, value: Any, loc: _Loc, path: str) -> ConfigError:
    names = [f.name for f in _init_fields(cls)]
    near = difflib.get_close_matches(str(key), names, n=1)
    hint = f"; did you mean '{near[0]}'?" if near else ""
    moved = getattr(cls, "MOVED_KEYS", {}).get(str(key))      # a key that moved elsewhere
    if moved:
        hint = f"; it moved: {moved}"
    return ConfigError(loc.label(), _join(path, key), _shown(value),
                       f"one of the keys of {cls.__name__} ({', '.join(names)}): "
                       f"'{key}' is an unknown key{hint}")


def _unwrap_optional(tp: Any) -> Any:
    origin = typing.get_origin(tp)
    if origin is Union or origin is types.UnionType:
        options = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(options) == 1:
            return options[0]
        dcs = [a for a in options if dataclasses.is_dataclass(a)]
        if len(dcs) == 1:
            return dcs[0]
    return tp


def _annotation_dataclasses(tp: Any) -> list[type]:
    if dataclasses.is_dataclass(tp):
        return [tp]
    out: list[type] = []
    for arg in typing.get_args(tp):
        if arg is not Ellipsis:
            out.extend(_annotation_dataclasses(arg))
    return out


def reachable_dataclasses(*schemas: type) -> list[type]:
    """Every dataclass reachable from ``schemas`` through field annotations, in discovery order."""
    seen: list[type] = []
    stack = list(schemas)
    while stack:
        cls = stack.pop(0)
        if cls in seen:
            continue
        seen.append(cls)
        hints = _hints(cls)
        for f in _init_fields(cls):
            stack.extend(_annotation_dataclasses(hints[f.name]))
    return seen


def schema_keys(schema: type, prefix: str = "") -> list[tuple[str, str, Mapping[str, Any]]]:
    """Every settable dotted key of ``schema``: ``(path, description, field metadata)``.

    Nested dataclasses are expanded; used for ``--set`` help and documentation.
    """
    out: list[tuple[str, str, Mapping[str, Any]]] = []
    hints = _hints(schema)
    for f in _init_fields(schema):
        tp = hints[f.name]
        path = _join(prefix, f.name)
        inner = _unwrap_optional(tp)
        if dataclasses.is_dataclass(inner):
            out.extend(schema_keys(inner, path))
        else:
            out.append((path, describe(tp, f.metadata), f.metadata))
    return out
