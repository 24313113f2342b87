"""Configuration loading: YAML files to frozen dataclasses, validated on load.

A schema is a (frozen) dataclass whose field annotations say what each key holds. The loader turns
a YAML mapping into an instance of the schema and rejects, with a :class:`~eco_sim.errors.ConfigError`
that names the file (and line), the dotted field path, the value found and what was expected:

- unknown keys (the message lists the allowed keys and suggests the nearest one);
- missing required keys (fields without a default);
- a value of the wrong type. Supported annotations: ``float`` (an int in YAML is accepted; a bool is
  never a number), ``int``, ``bool``, ``str``, ``Literal[...]`` choices, ``Optional[X]``/``X | None``,
  ``tuple[X, ...]``, ``tuple[X, Y]``, ``list[X]``, ``dict[str, X]``, ``pathlib.Path``, enums, ``Any``
  and nested dataclasses;
- non-finite numbers (``.nan``, ``.inf``) anywhere a number is expected;
- a number outside the range in the field's metadata: ``min``/``max`` are inclusive unless
  ``min_exclusive``/``max_exclusive`` is true; on a tuple or list the range applies to every element.
  ``unit`` in the metadata is quoted in the messages;
- a ``ValueError`` raised by the dataclass itself (``__post_init__`` cross-field checks). Raise
  :class:`InvalidField` there to name the offending sub-field precisely.

File references: where a nested dataclass is expected, a string is read as the path of a file (YAML,
or JSON if it ends in ``.json``) that holds that dataclass, relative to the directory of the file
that references it. A ``Path`` field is resolved the same way and must name an existing file. Errors
inside a referenced file name that file.

Overrides: :func:`apply_overrides` sets ``dotted.path=value`` items (the value is read with YAML
scalar rules) on a raw mapping, checking each path against the schema first. A schema field whose
metadata has ``overrides_of="<field>"`` (type ``dict[str, Any]``) holds such overrides, written in
the file itself, for the sub-tree ``<field>`` (the scenario's ``vehicle_overrides``); they are
applied before any command-line override, so ``--set`` has the last word.

YAML is read with PyYAML's safe loader (``yaml.SafeLoader``, the one behind ``yaml.safe_load``),
subclassed only to record line numbers, reject duplicate keys, and read ``1e-3`` as a number as
YAML 1.2 does (PyYAML's YAML 1.1 rules would make it a string).
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import enum
import json
import math
import os
import re
import types
import typing
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal, TypeVar, Union

import yaml

from eco_sim.errors import ConfigError

__all__ = [
    "EXTENDS",
    "InvalidField",
    "describe",
    "parse_scalar",
    "load",
    "load_yaml",
    "parse",
    "apply_overrides",
    "reachable_dataclasses",
    "schema_keys",
]

T = TypeVar("T")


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


# ------------------------------------------------------------------------------------------------
# YAML reading with provenance


class SourcedDict(dict):
    """A mapping read from a file: remembers the file, its directory and each key's line."""

    def __init__(self, *args, file: str = "<data>", base_dir: Path | None = None,
                 line: int | None = None, **kwargs):
        super().__init__(*args, **kwargs)
        self.file = file
        self.base_dir = base_dir if base_dir is not None else Path(".")
        self.line = line
        self.lines: dict[Any, int] = {}
        # key -> (label, base_dir) of the override or ``extends`` overlay that set it
        self.origins: dict[Any, tuple[str, Path]] = {}
        self.overrides_applied = False

    def __deepcopy__(self, memo):
        new = SourcedDict(file=self.file, base_dir=self.base_dir, line=self.line)
        memo[id(self)] = new
        for k, v in self.items():
            new[k] = copy.deepcopy(v, memo)
        new.lines = dict(self.lines)
        new.origins = dict(self.origins)
        new.overrides_applied = self.overrides_applied
        return new


class SourcedList(list):
    """A sequence read from a file: remembers the file and each item's line."""

    def __init__(self, *args, file: str = "<data>", base_dir: Path | None = None,
                 line: int | None = None):
        super().__init__(*args)
        self.file = file
        self.base_dir = base_dir if base_dir is not None else Path(".")
        self.line = line
        self.lines: list[int | None] = []
        self.origins: dict[int, tuple[str, Path]] = {}

    def __deepcopy__(self, memo):
        new = SourcedList(file=self.file, base_dir=self.base_dir, line=self.line)
        memo[id(self)] = new
        for v in self:
            new.append(copy.deepcopy(v, memo))
        new.lines = list(self.lines)
        new.origins = dict(self.origins)
        return new


_SafeBase = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Loader(_SafeBase):
    """``yaml.safe_load``'s loader, recording lines and rejecting duplicate keys."""

    eco_file = "<string>"
    eco_base_dir = Path(".")


# YAML 1.2 reads 1e-3 as a float; PyYAML (YAML 1.1) would make it the string '1e-3'.
_EXP_FLOAT = re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$")
_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _EXP_FLOAT, list("-+0123456789"))


def _construct_map(loader: _Loader, node):
    data = SourcedDict(file=loader.eco_file, base_dir=loader.eco_base_dir,
                       line=node.start_mark.line + 1)
    yield data
    loader.flatten_mapping(node)
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        line = key_node.start_mark.line + 1
        try:
            hash(key)
        except TypeError:
            raise ConfigError(f"{loader.eco_file}:{line}", "(YAML key)", key,
                              "a plain scalar as mapping key") from None
        if key in data:
            raise ConfigError(f"{loader.eco_file}:{line}", str(key), key,
                              f"each key once in a mapping (already given at line "
                              f"{data.lines[key]})")
        data[key] = loader.construct_object(value_node, deep=False)
        data.lines[key] = line


def _construct_seq(loader: _Loader, node):
    data = SourcedList(file=loader.eco_file, base_dir=loader.eco_base_dir,
                       line=node.start_mark.line + 1)
    yield data
    for item in node.value:
        data.append(loader.construct_object(item, deep=False))
        data.lines.append(item.start_mark.line + 1)


_Loader.add_constructor("tag:yaml.org,2002:map", _construct_map)
_Loader.add_constructor("tag:yaml.org,2002:seq", _construct_seq)


def _parse_yaml_text(text: str, file: str, base_dir: Path) -> Any:
    loader = _Loader(text)
    loader.eco_file = file
    loader.eco_base_dir = base_dir
    try:
        return loader.get_single_data()
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        line = mark.line + 1 if mark is not None else None
        lines = text.splitlines()
        shown = lines[line - 1].strip() if line and line <= len(lines) else ""
        what = " ".join(p for p in (e.context, e.problem) if p)
        col = f", column {mark.column + 1}" if mark is not None else ""
        raise ConfigError(f"{file}:{line}" if line else file, "(YAML syntax)", shown,
                          f"valid YAML ({what} at line {line}{col})") from None
    except yaml.YAMLError as e:
        raise ConfigError(file, "(YAML syntax)", None, f"valid YAML ({e})") from None
    finally:
        loader.dispose()


def _read_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(str(path), "(file)", str(path), "an existing file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigError(str(path), "(file)", str(path), f"a readable UTF-8 text file ({e})") from None


def load_yaml(path: str | Path) -> Any:
    """Read a YAML (or, by suffix, JSON) file into plain data that remembers file and lines.

    Mappings come back as :class:`SourcedDict` and sequences as :class:`SourcedList` (subclasses of
    ``dict``/``list``). Syntax errors raise :class:`ConfigError` with file and line.
    """
    path = Path(path)
    text = _read_text(path)
    if path.suffix.lower() == ".json":
        try:
            return _sourced(json.loads(text), str(path), path.parent)
        except json.JSONDecodeError as e:
            shown = text.splitlines()[e.lineno - 1].strip() if text.splitlines() else ""
            raise ConfigError(f"{path}:{e.lineno}", "(JSON syntax)", shown[:80],
                              f"valid JSON ({e.msg} at line {e.lineno}, column {e.colno})") from None
    return _parse_yaml_text(text, str(path), path.parent)


def _sourced(obj: Any, file: str, base_dir: Path) -> Any:
    """Deep copy of plain data as Sourced containers (no line numbers)."""
    if isinstance(obj, Mapping):
        out = SourcedDict(file=file, base_dir=base_dir)
        if isinstance(obj, SourcedDict):
            out.file, out.base_dir, out.line = obj.file, obj.base_dir, obj.line
            out.lines, out.origins = dict(obj.lines), dict(obj.origins)
            out.overrides_applied = obj.overrides_applied
        for k, v in obj.items():
            out[k] = _sourced(v, out.file, out.base_dir)
        return out
    if isinstance(obj, (list, tuple)):
        out = SourcedList(file=file, base_dir=base_dir)
        if isinstance(obj, SourcedList):
            out.file, out.base_dir, out.line = obj.file, obj.base_dir, obj.line
        for v in obj:
            out.append(_sourced(v, out.file, out.base_dir))
        out.lines = list(obj.lines) if isinstance(obj, SourcedList) else [None] * len(out)
        if isinstance(obj, SourcedList):
            out.origins = dict(obj.origins)
        return out
    return obj


# ------------------------------------------------------------------------------------------------
# Locations and messages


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


def _fmt_num(x: float) -> str:
    """``0`` rather than ``0.0`` for whole bounds, so a message reads "> 0"."""
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e15:
        return repr(int(x))
    return repr(x)


def _range_text(meta: Mapping[str, Any]) -> str:
    lo, hi = meta.get("min"), meta.get("max")
    lo_x, hi_x = bool(meta.get("min_exclusive")), bool(meta.get("max_exclusive"))
    if lo is not None and hi is not None:
        return f"in {'(' if lo_x else '['}{_fmt_num(lo)}, {_fmt_num(hi)}{')' if hi_x else ']'}"
    if lo is not None:
        return f"{'>' if lo_x else '>='} {_fmt_num(lo)}"
    if hi is not None:
        return f"{'<' if hi_x else '<='} {_fmt_num(hi)}"
    return ""


def _unit_text(meta: Mapping[str, Any]) -> str:
    unit = meta.get("unit")
    return f" [{unit}]" if unit and unit not in ("-", "1") else ""


def describe(tp: Any, meta: Mapping[str, Any] | None = None) -> str:
    """Human description of what an annotation accepts, with range and unit from ``meta``."""
    meta = meta or {}
    rng = _range_text(meta)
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


# ------------------------------------------------------------------------------------------------
# Conversion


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
    return ConfigError(loc.label(), _join(path, key), _shown(value),
                       f"one of the keys of {cls.__name__} ({', '.join(names)}): "
                       f"'{key}' is an unknown key{hint}")


def _resolve_path(value: str, loc: _Loc) -> Path:
    p = Path(value)
    return p if p.is_absolute() else Path(os.path.normpath(loc.base_dir / p))


def _load_reference(cls: type, value: str, loc: _Loc, path: str) -> tuple[Any, _Loc]:
    target = _resolve_path(value, loc)
    if not target.is_file():
        raise ConfigError(loc.label(), path, value,
                          f"the path of an existing file holding {cls.__name__}, relative to "
                          f"the referencing file's folder ({target} does not exist)")
    key = str(target.resolve())
    if key in loc.chain:
        raise ConfigError(loc.label(), path, value, "a file reference without a cycle")
    data = load_yaml(target)
    return data, _Loc(str(target), None, target.parent, loc.chain + (key,))


def _check_range(value: Any, meta: Mapping[str, Any], loc: _Loc, path: str, container: Any) -> None:
    lo, hi = meta.get("min"), meta.get("max")
    if lo is None and hi is None:
        return
    if isinstance(value, (tuple, list)):
        for i, item in enumerate(value):
            sub = container[i] if isinstance(container, (list, tuple)) and i < len(container) else None
            _check_range(item, meta, _child_loc(container, i, loc), _join(path, i), sub)
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return
    ok = True
    if lo is not None:
        ok = value > lo if meta.get("min_exclusive") else value >= lo
    if ok and hi is not None:
        ok = value < hi if meta.get("max_exclusive") else value <= hi
    if not ok:
        kind = "an integer" if isinstance(value, int) else "a number"
        shown = container if isinstance(container, (int, float)) and not isinstance(container, bool) else value
        raise ConfigError(loc.label(), path, shown, f"{kind} {_range_text(meta)}{_unit_text(meta)}")


def _convert(tp: Any, value: Any, loc: _Loc, path: str, meta: Mapping[str, Any]) -> Any:
    origin = typing.get_origin(tp)
    if tp is Any:
        return value
    if origin is Union or origin is types.UnionType:
        args = typing.get_args(tp)
        if value is None:
            if type(None) in args:
                return None
            raise ConfigError(loc.label(), path, value, describe(tp, meta))
        options = [a for a in args if a is not type(None)]
        if len(options) == 1:
            try:
                return _convert(options[0], value, loc, path, meta)
            except ConfigError as e:
                if e.field != path or type(None) not in args:
                    raise
                raise ConfigError(e.file, e.field, e.value, e.expected + " or null") from None
        # A mapping (or a file reference) can only mean the one dataclass option: report its own
        # errors rather than "none of the options matched".
        dcs = [a for a in options if dataclasses.is_dataclass(a)]
        textual = any(a is str or typing.get_origin(a) is Literal
                      or (isinstance(a, type) and issubclass(a, (Path, enum.Enum))) for a in options)
        if len(dcs) == 1 and (isinstance(value, Mapping) or (isinstance(value, str) and not textual)):
            return _build(dcs[0], value, loc, path)
        first_error = None
        for option in options:
            try:
                return _convert(option, value, loc, path, meta)
            except ConfigError as e:
                first_error = first_error or e
        raise ConfigError(loc.label(), path, _shown(value), describe(tp, meta)) from first_error
    if origin is Literal:
        choices = typing.get_args(tp)
        for choice in choices:
            if value == choice and type(value) is type(choice):
                return choice
        raise ConfigError(loc.label(), path, _shown(value), describe(tp, meta))
    if dataclasses.is_dataclass(tp):
        return _build(tp, value, loc, path)
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(loc.label(), path, _shown(value), describe(tp, meta))
        try:
            number = float(value)
        except OverflowError:
            number = math.inf
        if not math.isfinite(number):
            raise ConfigError(loc.label(), path, value, describe(tp, meta))
        return number
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(loc.label(), path, _shown(value), describe(tp, meta))
        return int(value)
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(loc.label(), path, _shown(value), describe(tp, meta))
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(loc.label(), path, _shown(value), describe(tp, meta))
        return value
    if isinstance(tp, type) and issubclass(tp, Path):
        if not isinstance(value, str) or not value:
            raise ConfigError(loc.label(), path, _shown(value), describe(tp, meta))
        return _existing_file(value, loc, path)
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        for member in tp:
            if value == member.value and type(value) is type(member.value):
                return member
        raise ConfigError(loc.label(), path, _shown(value), describe(tp, meta))
    if origin in (tuple, list, Sequence) or tp in (tuple, list):
        if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, (list, tuple)):
            raise ConfigError(loc.label(), path, _shown(value), describe(tp, meta))
        args = typing.get_args(tp)
        if origin is tuple and args and (len(args) != 2 or args[1] is not Ellipsis):
            if len(value) != len(args):
                raise ConfigError(loc.label(), path, _shown(value),
                                  describe(tp, meta) + f", got {len(value)} items")
            items = tuple(_convert(a, v, _child_loc(value, i, loc), _join(path, i), meta)
                          for i, (a, v) in enumerate(zip(args, value)))
            return items
        item_tp = args[0] if args else Any
        items = [_convert(item_tp, v, _child_loc(value, i, loc), _join(path, i), meta)
                 for i, v in enumerate(value)]
        return list(items) if origin is list or tp is list else tuple(items)
    if origin in (dict, Mapping) or tp is dict:
        if not isinstance(value, Mapping):
            raise ConfigError(loc.label(), path, _shown(value), describe(tp, meta))
        args = typing.get_args(tp)
        value_tp = args[1] if args else Any
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise ConfigError(_child_loc(value, k, loc).label(), _join(path, k), k,
                                  "a string key")
            out[k] = _convert(value_tp, v, _child_loc(value, k, loc), _join(path, k), meta)
        return out
    raise TypeError(f"schema annotation {tp!r} at '{path}' is not supported by the config loader")


def _build(cls: type, value: Any, loc: _Loc, path: str) -> Any:
    if isinstance(value, str):
        value, loc = _load_reference(cls, value, loc, path)
    loc = _node_loc(value, loc)
    if not isinstance(value, Mapping):
        raise ConfigError(loc.label(), path or "(top level)", _shown(value),
                          f"a mapping of {cls.__name__} keys ({_allowed_keys_text(cls)})")
    if EXTENDS in value and EXTENDS not in {f.name for f in _init_fields(cls)}:
        value = _resolve_extends(cls, value, loc, path)
    if isinstance(value, SourcedDict) and not value.overrides_applied:
        value = _apply_declared_overrides(cls, value, path)
    fields = _init_fields(cls)
    names = {f.name for f in fields}
    for key in value:
        if key not in names:
            raise _unknown_key_error(cls, key, value[key], _child_loc(value, key, loc), path)
    hints = _hints(cls)
    kwargs = {}
    for f in fields:
        fpath = _join(path, f.name)
        if f.name not in value:
            if _is_required(f):
                raise ConfigError(loc.label(), fpath, MISSING,
                                  describe(hints[f.name], f.metadata) + " (required key)")
            continue
        floc = _child_loc(value, f.name, loc)
        raw = value[f.name]
        converted = _convert(hints[f.name], raw, floc, fpath, f.metadata)
        _check_range(converted, f.metadata, floc, fpath, raw)
        if f.metadata.get("unit") == "path" and isinstance(converted, str):
            converted = str(_existing_file(converted, floc, fpath))
        kwargs[f.name] = converted
    try:
        return cls(**kwargs)
    except (InvalidField, ConfigError) as e:
        # ConfigError from a dataclass's own checks names the class, not the file: re-aim it.
        eloc = _loc_at(value, e.field, loc)
        raise ConfigError(eloc.label(), _join(path, e.field) if e.field else path or "(top level)",
                          _shown(e.value), e.expected) from None
    except (ValueError, TypeError) as e:
        raise ConfigError(loc.label(), path or "(top level)", _Shown(dict(value)), str(e)) from None


EXTENDS = "extends"
"""Key that makes a mapping start from another file of the same schema and change some keys."""


def _existing_file(value: str, loc: _Loc, path: str) -> Path:
    target = _resolve_path(value, loc)
    if not target.is_file():
        raise ConfigError(loc.label(), path, value,
                          f"the path of an existing file, relative to the referencing file's "
                          f"folder ({target} does not exist)")
    return target


def _resolve_extends(cls: type, value: Mapping, loc: _Loc, path: str) -> SourcedDict:
    """``{extends: base.yaml, k: v}``: the mapping of ``base.yaml`` with ``k`` replaced by ``v``.

    Nested mappings merge key by key (a nested file reference in the base is read first), so an
    overlay may change one parameter of a sub-system; any other value replaces the base's.
    """
    ref = value[EXTENDS]
    rloc = _child_loc(value, EXTENDS, loc)
    if not isinstance(ref, str):
        raise ConfigError(rloc.label(), _join(path, EXTENDS), _shown(ref),
                          f"the relative path of a file holding {cls.__name__}")
    base, bloc = _load_reference(cls, ref, rloc, _join(path, EXTENDS))
    if not isinstance(base, Mapping):
        raise ConfigError(bloc.label(), path or "(top level)", _shown(base),
                          f"a mapping of {cls.__name__} keys ({_allowed_keys_text(cls)})")
    if EXTENDS in base:
        base = _resolve_extends(cls, base, bloc, path)
    overlay = _sourced(value, getattr(value, "file", loc.file), getattr(value, "base_dir", loc.base_dir))
    del overlay[EXTENDS]
    return _merge(cls, _sourced(base, bloc.file, bloc.base_dir), overlay, bloc, path)


def _merge(cls: Any, base: SourcedDict, overlay: SourcedDict, loc: _Loc, path: str) -> SourcedDict:
    hints = _hints(cls) if dataclasses.is_dataclass(cls) else {}
    for key, new in overlay.items():
        label = _child_loc(overlay, key, loc)
        old = base.get(key)
        field_tp = _unwrap_optional(hints.get(key, Any))
        if isinstance(new, Mapping) and EXTENDS not in new and dataclasses.is_dataclass(field_tp):
            if isinstance(old, str):
                old, _ = _load_reference(field_tp, old, _child_loc(base, key, loc), _join(path, key))
            if isinstance(old, Mapping):
                if EXTENDS in old:
                    old = _resolve_extends(field_tp, old, _node_loc(old, loc), _join(path, key))
                merged = _merge(field_tp, _sourced(old, getattr(old, "file", loc.file),
                                                   getattr(old, "base_dir", loc.base_dir)),
                                _sourced(new, overlay.file, overlay.base_dir), loc, _join(path, key))
                base[key] = merged
                continue
        base[key] = new
        base.origins[key] = (label.label(), label.base_dir)
        base.lines.pop(key, None)
    return base


def parse(schema: type[T], data: Any, *, file: str | Path = "<data>",
          base_dir: str | Path | None = None, path: str = "") -> T:
    """Build ``schema`` from plain data (e.g. from :func:`load_yaml`), validating everything.

    ``file`` names the source in messages when ``data`` carries no provenance of its own, and
    ``base_dir`` is where relative file references are resolved (default: the current directory).
    """
    base = Path(base_dir) if base_dir is not None else Path(".")
    if isinstance(data, (Mapping, list, tuple)) and not isinstance(data, (SourcedDict, SourcedList)):
        data = _sourced(data, str(file), base)
    return _build(schema, data, _Loc(str(file), None, base), path)


def load(schema: type[T], path: str | Path, overrides: Sequence[str] = ()) -> T:
    """Load a YAML file as ``schema``, after applying ``--set``-style ``overrides`` (see
    :func:`apply_overrides`). Every failure is a :class:`ConfigError`."""
    raw = load_yaml(path)
    loc = _Loc(str(path), None, Path(path).parent)
    if not isinstance(raw, Mapping):
        raise ConfigError(str(path), "(top level)", _shown(raw),
                          f"a mapping of {schema.__name__} keys ({_allowed_keys_text(schema)})")
    raw = _apply_declared_overrides(schema, raw, "")
    if overrides:
        raw = apply_overrides(raw, overrides, schema)
    return _build(schema, raw, loc, "")


# ------------------------------------------------------------------------------------------------
# Overrides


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


def parse_scalar(text: str, label: str = "<override>", field: str = "(value)") -> Any:
    """Read one override value with YAML rules (``1200`` int, ``1.5e3`` float, ``true``, ``[1, 2]``)."""
    expected = "a value after '=' written as a YAML scalar or flow list (1200, 1.5e3, true, [1, 2])"
    if text.strip() == "":
        raise ConfigError(label, field, text, expected)
    try:
        value = _parse_yaml_text(text, label, Path("."))
    except ConfigError as e:
        raise ConfigError(label, field, text, f"{expected}; {e.expected}") from None
    return _plain(value)


def _plain(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_plain(v) for v in obj]
    return obj


_KEY_RE = re.compile(r"^([^.\[\]]+)((?:\[\d+\])*)$")


def _split_path(dotted: str, label: str) -> list[Any]:
    keys: list[Any] = []
    for part in dotted.split("."):
        m = _KEY_RE.match(part.strip())
        if not m:
            raise ConfigError(label, dotted, dotted,
                              "a dotted key path such as 'vehicle.body.mass_kg' or 'gears.ratios[0]'")
        keys.append(m.group(1))
        keys.extend(int(i) for i in re.findall(r"\[(\d+)\]", m.group(2)))
    return keys


def _set_path(root: SourcedDict, schema: type, keys: list[Any], value: Any, label: str,
              dotted: str, value_base: Path) -> None:
    """Walk ``keys`` from ``root`` along ``schema``; resolve file references on the way; set."""
    types_along = _schema_walk(schema, keys, value, label, root.base_dir)
    node: Any = root
    loc = _Loc(root.file, root.line, root.base_dir)
    walked = ""
    for depth, key in enumerate(keys):
        last = depth == len(keys) - 1
        child_tp = types_along[depth]
        # descend in the data
        if isinstance(key, int):
            if not isinstance(node, list) or key >= len(node):
                n = len(node) if isinstance(node, list) else 0
                raise ConfigError(label, _join(walked, key), value,
                                  f"an index below {n}, the length of '{walked}' in the file")
        if last:
            if isinstance(node, (SourcedDict, SourcedList)):
                node.origins[key] = (label, value_base)
            if isinstance(node, SourcedDict):
                node.lines.pop(key, None)
            node[key] = _sourced(value, label, value_base) if isinstance(value, (list, dict)) else value
            return
        if isinstance(key, int):
            child = node[key]
        else:
            child = node.get(key)
            if child is None:
                child = SourcedDict(file=label, base_dir=loc.base_dir)
                node[key] = child
        child_dc = _unwrap_optional(child_tp)
        if isinstance(child, str) and dataclasses.is_dataclass(child_dc):
            data, rloc = _load_reference(child_dc, child, _child_loc(node, key, loc), _join(walked, key))
            if not isinstance(data, Mapping):
                raise ConfigError(rloc.label(), _join(walked, key), _shown(data),
                                  f"a mapping of {child_dc.__name__} keys")
            child = _apply_declared_overrides(child_dc, data, _join(walked, key))
            node[key] = child
        elif isinstance(child, Mapping) and not isinstance(child, SourcedDict):
            child = _sourced(child, loc.file, loc.base_dir)
            node[key] = child
        if not isinstance(child, (Mapping, list)):
            raise ConfigError(label, _join(walked, key), _shown(child),
                              f"a mapping or list at '{_join(walked, key)}' to set '{dotted}' in")
        loc = _Loc(getattr(child, "file", loc.file), getattr(child, "line", None),
                   getattr(child, "base_dir", loc.base_dir))
        node = child
        walked = _join(walked, key)


def _schema_walk(schema: type, keys: list[Any], value: Any, label: str, base_dir: Path) -> list[Any]:
    """The annotation at each step of ``keys`` through ``schema``; a path not in it is an error."""
    out = []
    tp: Any = schema
    walked = ""
    for key in keys:
        tp = _unwrap_optional(tp)
        if dataclasses.is_dataclass(tp):
            if isinstance(key, int):
                raise ConfigError(label, _join(walked, key), value,
                                  f"a key of {tp.__name__} ({_allowed_keys_text(tp)})")
            fields = {f.name: f for f in _init_fields(tp)}
            if key not in fields:
                raise _unknown_key_error(tp, key, value, _Loc(label, None, base_dir), walked)
            child_tp = _hints(tp)[key]
        elif typing.get_origin(tp) in (dict, Mapping) or tp is dict:
            if isinstance(key, int):
                raise ConfigError(label, _join(walked, key), value, "a string key")
            args = typing.get_args(tp)
            child_tp = args[1] if args else Any
        elif typing.get_origin(tp) in (tuple, list) or tp in (tuple, list):
            if not isinstance(key, int):
                raise ConfigError(label, _join(walked, key), value,
                                  f"an index [i] into the list '{walked}'")
            args = typing.get_args(tp)
            if typing.get_origin(tp) is tuple and args and (len(args) != 2 or args[1] is not Ellipsis):
                child_tp = args[key] if key < len(args) else Any
            else:
                child_tp = args[0] if args else Any
        else:
            raise ConfigError(label, _join(walked, key), value,
                              f"a path that ends at '{walked}' ({describe(tp)} has no sub-keys)")
        out.append(child_tp)
        tp = child_tp
        walked = _join(walked, key)
    return out


def apply_overrides(mapping: Mapping[str, Any], overrides: Sequence[str] | Mapping[str, Any],
                    schema: type, *, label: str | None = None,
                    base_dir: str | Path | None = None) -> SourcedDict:
    """Return a copy of ``mapping`` with ``overrides`` set, each path checked against ``schema``.

    ``overrides`` is a sequence of ``"dotted.path=value"`` strings (values read with YAML scalar
    rules: ``1200`` is an int, ``1.2e3`` a float, ``true`` a bool, ``[1, 2]`` a list) or a mapping
    from dotted path to an already-parsed value. A path may go through a file reference (the
    referenced file is read and the value set in its copy) and index lists (``ratios[0]``). A path
    that is not in the schema is a :class:`ConfigError`; values are validated later, when the
    mapping is parsed, and their errors name the override. A file path given as a value is
    relative to ``base_dir`` (default: the current directory).
    """
    root = _sourced(mapping, getattr(mapping, "file", "<data>"),
                    getattr(mapping, "base_dir", Path(".")))
    base = Path(base_dir) if base_dir is not None else Path(".")
    if not isinstance(overrides, Mapping):
        parsed = []
        for text in overrides:
            item_label = label or f"--set {text}"
            if not isinstance(text, str) or "=" not in text:
                raise ConfigError(item_label, str(text), text, "an override of the form key.path=value")
            dotted, _, raw = text.partition("=")
            parsed.append((dotted.strip(), parse_scalar(raw, item_label, dotted.strip()), item_label))
    else:
        parsed = [(k, v, label or f"override {k}={v!r}") for k, v in overrides.items()]
    for dotted, value, item_label in parsed:
        if not dotted:
            raise ConfigError(item_label, "(key)", dotted, "a non-empty key path before '='")
        _set_path(root, schema, _split_path(dotted, item_label), value, item_label, dotted, base)
    return root


def _apply_declared_overrides(cls: type, data: Mapping, path: str) -> Any:
    """Apply the fields of ``cls`` marked ``overrides_of`` to their target sub-tree of ``data``."""
    if not dataclasses.is_dataclass(cls) or not isinstance(data, Mapping):
        return data
    marked = [f for f in _init_fields(cls) if f.metadata.get("overrides_of")]
    if isinstance(data, SourcedDict) and data.overrides_applied:
        return data
    if not marked:
        if isinstance(data, SourcedDict):
            data.overrides_applied = True
        return data
    root = _sourced(data, getattr(data, "file", "<data>"), getattr(data, "base_dir", Path(".")))
    root.overrides_applied = True
    for f in marked:
        entries = root.get(f.name)
        if entries is None:
            continue
        floc = _child_loc(root, f.name, _Loc(root.file, root.line, root.base_dir))
        if not isinstance(entries, Mapping):
            raise ConfigError(floc.label(), _join(path, f.name), _shown(entries),
                              "a mapping from dotted parameter path to value")
        target = f.metadata["overrides_of"]
        for key, value in entries.items():
            kloc = _child_loc(entries, key, floc)
            item_label = f"{kloc.label()} ({_join(path, f.name)}: '{key}')"
            if not isinstance(key, str):
                raise ConfigError(kloc.label(), _join(_join(path, f.name), key), key,
                                  "a dotted parameter path as key")
            dotted = f"{target}.{key}"
            _set_path(root, cls, _split_path(dotted, item_label), _plain(value), item_label,
                      dotted, kloc.base_dir)
    return root


# ------------------------------------------------------------------------------------------------
# Schema introspection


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
