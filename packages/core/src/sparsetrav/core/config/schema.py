"""Dataclass configs <-> plain data, with strict, helpful type checking.

A config is a tree of dataclasses whose fields carry type hints. ``from_data``
builds one from plain data (what YAML gives), checking every key and value;
``to_data`` turns one into plain data that ``yaml.safe_dump`` can write.
Supported field types: bool, int, float, str, pathlib.Path, Enum subclasses,
Literal[...], Optional[X] / X | None, tuple[X, ...] and fixed tuples, list[X],
dict[str, X], and nested dataclasses.
"""

from __future__ import annotations

import dataclasses
import difflib
import enum
import pathlib
import types
import typing
from typing import Any, Literal, Union, get_args, get_origin


class ConfigError(ValueError):
    """A config key or value that does not fit the schema.

    ``key`` is the dotted path of the offending field, ``message`` what is wrong,
    ``expected`` the type the schema asks for and ``suggestion`` the closest valid
    key, if any.
    """

    def __init__(self, key: str, message: str, expected: str | None = None,
                 suggestion: str | None = None) -> None:
        self.key = key
        self.message = message
        self.expected = expected
        self.suggestion = suggestion
        parts = [f"{key or '<root>'}: {message}"]
        if expected:
            parts.append(f"expected {expected}")
        if suggestion:
            parts.append(f"did you mean '{suggestion}'?")
        super().__init__("; ".join(parts))


def type_name(tp: Any) -> str:
    """A readable name for a type hint, e.g. ``tuple[float, float]``."""
    origin = get_origin(tp)
    if origin is None:
        if isinstance(tp, type):
            return tp.__name__
        return str(tp).replace("typing.", "")
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in get_args(tp))
    if origin in (Union, types.UnionType):
        return " | ".join(type_name(a) for a in get_args(tp))
    args = ", ".join("..." if a is Ellipsis else type_name(a) for a in get_args(tp))
    return f"{getattr(origin, '__name__', str(origin))}[{args}]"


def field_types(cls: type) -> dict[str, Any]:
    """Resolved type hints of a dataclass's init fields."""
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in dataclasses.fields(cls) if f.init}


def closest(key: str, candidates: list[str]) -> str | None:
    match = difflib.get_close_matches(key, candidates, n=1, cutoff=0.5)
    return match[0] if match else None


def all_keys(cls: type, prefix: str = "") -> list[str]:
    """Every dotted leaf and branch key of a dataclass tree (for suggestions)."""
    keys = []
    for name, tp in field_types(cls).items():
        path = f"{prefix}{name}"
        keys.append(path)
        sub = _dataclass_in(tp)
        if sub is not None:
            keys.extend(all_keys(sub, path + "."))
    return keys


def _dataclass_in(tp: Any) -> type | None:
    if dataclasses.is_dataclass(tp) and isinstance(tp, type):
        return tp
    if get_origin(tp) in (Union, types.UnionType):
        for a in get_args(tp):
            if dataclasses.is_dataclass(a) and isinstance(a, type):
                return a
    return None


def from_data(cls: type, data: Any, key: str = "") -> Any:
    """Build dataclass ``cls`` from a mapping; missing fields keep their defaults."""
    return coerce(cls, data, key)


def _from_mapping(cls: type, data: Any, key: str) -> Any:
    if isinstance(data, cls):
        return data
    if not isinstance(data, dict):
        raise ConfigError(key, f"got {type(data).__name__} {data!r}",
                          expected=f"a mapping for {cls.__name__}")
    types_ = field_types(cls)
    kwargs = {}
    for k, v in data.items():
        path = f"{key}.{k}" if key else str(k)
        if k not in types_:
            suggestion = closest(str(k), list(types_))
            full = f"{key}.{suggestion}" if (key and suggestion) else suggestion
            raise ConfigError(path, f"unknown key in {cls.__name__}",
                              expected="one of " + ", ".join(types_), suggestion=full)
        kwargs[k] = coerce(types_[k], v, path)
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(key, str(exc)) from exc


def coerce(tp: Any, value: Any, key: str) -> Any:
    """Check ``value`` against type hint ``tp``, converting where it is lossless."""
    if tp is Any:
        return value
    origin = get_origin(tp)
    if dataclasses.is_dataclass(tp) and isinstance(tp, type):
        return _from_mapping(tp, value, key)
    if origin in (Union, types.UnionType):
        args = get_args(tp)
        if value is None and type(None) in args:
            return None
        errors = []
        for a in args:
            if a is type(None):
                continue
            try:
                return coerce(a, value, key)
            except ConfigError as exc:
                errors.append(exc)
        raise ConfigError(key, f"got {value!r}", expected=type_name(tp))
    if origin is Literal:
        if value in get_args(tp):
            return value
        raise ConfigError(key, f"got {value!r}", expected=type_name(tp),
                          suggestion=closest(str(value), [str(a) for a in get_args(tp)]))
    if origin is tuple:
        args = get_args(tp)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(key, f"got {value!r}", expected=type_name(tp))
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(coerce(args[0], v, f"{key}[{i}]") for i, v in enumerate(value))
        if len(value) != len(args):
            raise ConfigError(key, f"got {len(value)} items {list(value)!r}",
                              expected=type_name(tp))
        return tuple(coerce(a, v, f"{key}[{i}]")
                     for i, (a, v) in enumerate(zip(args, value, strict=True)))
    if origin is list:
        (arg,) = get_args(tp) or (Any,)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(key, f"got {value!r}", expected=type_name(tp))
        return [coerce(arg, v, f"{key}[{i}]") for i, v in enumerate(value)]
    if origin is dict:
        kt, vt = get_args(tp) or (Any, Any)
        if not isinstance(value, dict):
            raise ConfigError(key, f"got {value!r}", expected=type_name(tp))
        return {coerce(kt, k, key): coerce(vt, v, f"{key}.{k}") for k, v in value.items()}
    if tp is bool:
        if isinstance(value, bool):
            return value
        raise ConfigError(key, f"got {value!r}", expected="bool")
    if tp is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        if isinstance(value, float) and value.is_integer():
            return int(value)
        raise ConfigError(key, f"got {value!r}", expected="int")
    if tp is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        if isinstance(value, str):
            # YAML 1.1 reads "3e-4" (no dot) as a string; it is a float to any reader.
            try:
                return float(value)
            except ValueError:
                pass
        raise ConfigError(key, f"got {value!r}", expected="float")
    if tp is str:
        if isinstance(value, str):
            return value
        raise ConfigError(key, f"got {type(value).__name__} {value!r}", expected="str")
    if tp is pathlib.Path:
        if isinstance(value, (str, pathlib.Path)):
            return pathlib.Path(value)
        raise ConfigError(key, f"got {value!r}", expected="path")
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        if isinstance(value, tp):
            return value
        names = [m.name for m in tp]
        values = [m.value for m in tp]
        if value in values:
            return tp(value)
        if value in names:
            return tp[value]
        raise ConfigError(key, f"got {value!r}", expected=f"one of {', '.join(map(str, values))}",
                          suggestion=closest(str(value), [str(v) for v in values]))
    if isinstance(tp, type):
        if isinstance(value, tp):
            return value
        raise ConfigError(key, f"got {type(value).__name__} {value!r}", expected=type_name(tp))
    return value


def to_data(cfg: Any) -> Any:
    """Plain data (dict/list/scalars) for a config tree, ready for YAML."""
    if dataclasses.is_dataclass(cfg) and not isinstance(cfg, type):
        return {f.name: to_data(getattr(cfg, f.name)) for f in dataclasses.fields(cfg) if f.init}
    if isinstance(cfg, enum.Enum):
        return cfg.value
    if isinstance(cfg, types.FunctionType):  # a reward term's func: shown, not read back
        return f"{cfg.__module__}:{cfg.__qualname__}"
    if isinstance(cfg, pathlib.Path):
        return str(cfg)
    if isinstance(cfg, (list, tuple)):
        return [to_data(v) for v in cfg]
    if isinstance(cfg, dict):
        return {k: to_data(v) for k, v in cfg.items()}
    return cfg
