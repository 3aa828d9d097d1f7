"""``--set path.to.field=value`` overrides on a dataclass config tree.

The value is parsed as YAML (so ``0.03``, ``true``, ``[0.7, 1.2]`` and
``null`` mean what they look like) and then checked against the field's type.
Overrides never mutate the input: frozen and plain dataclasses alike get a new
tree built with :func:`dataclasses.replace`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from typing import Any

import yaml

from sparsetrav.core.config.schema import (
    ConfigError,
    _dataclass_in,
    all_keys,
    closest,
    coerce,
    field_types,
)


def parse_override(text: str) -> tuple[str, Any]:
    """Split ``key=value`` and parse the value as YAML."""
    if "=" not in text:
        raise ConfigError(text, "an override must look like path.to.field=value",
                          expected="KEY=VALUE")
    key, raw = text.split("=", 1)
    key = key.strip()
    if not key:
        raise ConfigError(text, "empty key before '='", expected="KEY=VALUE")
    try:
        value = yaml.safe_load(raw) if raw.strip() else ""
    except yaml.YAMLError as exc:
        raise ConfigError(key, f"value {raw!r} is not valid YAML "
                          f"({exc.__class__.__name__})") from exc
    return key, value


def set_path(cfg: Any, key: str, value: Any, prefix: str = "") -> Any:
    """A copy of ``cfg`` with the dotted field ``key`` set to ``value`` (type-checked).

    ``prefix`` is where ``cfg`` sits in the command's key space (``"env."`` for an
    EnvConfig a command reaches as ``env.*``): errors name keys and sections with it.
    """
    root = type(cfg)
    parts = key.split(".")

    def recurse(node: Any, i: int, at: str) -> Any:
        name = parts[i]
        path = f"{at}{name}"
        if not (dataclasses.is_dataclass(node) and not isinstance(node, type)):
            raise ConfigError(prefix + at.rstrip("."), f"is a {type(node).__name__}, not a "
                              f"section; cannot set {prefix + key!r}",
                              suggestion=_prefixed(prefix, closest(key, all_keys(root))))
        types_ = field_types(type(node))
        if name not in types_:
            section = (prefix + at).rstrip(".")
            where = f"section {section} ({type(node).__name__})" if section else type(node).__name__
            raise ConfigError(prefix + key, f"unknown key in {where}",
                              expected="one of " + ", ".join(prefix + at + n for n in types_),
                              suggestion=_prefixed(prefix, _suggest(root, parts, i, at,
                                                                    list(types_))))
        if i == len(parts) - 1:
            new = coerce(types_[name], value, prefix + path)
        else:
            child = getattr(node, name)
            if child is None and _dataclass_in(types_[name]) is not None:
                child = _dataclass_in(types_[name])()
            new = recurse(child, i + 1, path + ".")
        try:
            return dataclasses.replace(node, **{name: new})
        except (TypeError, ValueError) as exc:
            if isinstance(exc, ConfigError):
                raise
            raise ConfigError(prefix + path, str(exc)) from exc

    return recurse(cfg, 0, "")


def _prefixed(prefix: str, key: str | None) -> str | None:
    return None if key is None else prefix + key


def _suggest(root: type, parts: list[str], i: int, prefix: str, names: list[str]) -> str | None:
    """The closest valid key: mend the first wrong part, keep the rest if that is valid."""
    best = closest(parts[i], names)
    if best is None:
        return closest(".".join(parts), all_keys(root))
    mended = ".".join([*parts[:i], best, *parts[i + 1:]])
    return mended if mended in all_keys(root) else prefix + best


def apply_overrides(cfg: Any, overrides: Iterable[str], prefix: str = "") -> Any:
    """Apply ``KEY=VALUE`` strings in order and return the new config (``prefix``: see
    :func:`set_path`)."""
    for text in overrides:
        key, value = parse_override(text)
        cfg = set_path(cfg, key, value, prefix)
    return cfg
