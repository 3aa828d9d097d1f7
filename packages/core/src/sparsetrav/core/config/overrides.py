"""``--set path.to.field=value`` overrides on a dataclass config tree.

The value is parsed as YAML (so ``0.03``, ``true``, ``[0.7, 1.2]`` and
``null`` mean what they look like) and then checked against the field's type.
Overrides never mutate the input: frozen and plain dataclasses alike get a new
tree built with :func:`dataclasses.replace`. A ``dict`` field is entered by its keys
(``rewards.fall.weight``, see :func:`_set_entry`); a config class may map retired flat
keys (dotted, relative to the class) to the keys that replace them in a ``ClassVar``
``override_aliases`` (``{"fall": ("rewards.fall.weight",)}``); a class inherits its bases'
aliases.
"""

from __future__ import annotations

import dataclasses
import typing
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

    def recurse(node: Any, i: int, at: str, tp: Any = None) -> Any:
        name = parts[i]
        path = f"{at}{name}"
        if isinstance(node, dict):
            return _set_entry(node, tp, name, i == len(parts) - 1,
                              lambda child, vt: recurse(child, i + 1, path + ".", vt),
                              prefix + at.rstrip("."), value, prefix + path)
        if not (dataclasses.is_dataclass(node) and not isinstance(node, type)):
            raise ConfigError(prefix + at.rstrip("."), f"is a {type(node).__name__}, not a "
                              f"section; cannot set {prefix + key!r}",
                              suggestion=_prefixed(prefix, closest(key, all_keys(root))))
        types_ = field_types(type(node))
        targets = _aliases(type(node)).get(".".join(parts[i:]))
        if targets:  # a retired key: set the keys it now names
            for target in targets:
                node = set_path(node, target, value, prefix + at)
            return node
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
            new = recurse(child, i + 1, path + ".", types_[name])
        try:
            return dataclasses.replace(node, **{name: new})
        except (TypeError, ValueError) as exc:
            if isinstance(exc, ConfigError):
                raise
            raise ConfigError(prefix + path, str(exc)) from exc

    return recurse(cfg, 0, "")


def _aliases(cls: type) -> dict[str, tuple[str, ...]]:
    """The ``override_aliases`` of ``cls`` and its bases (a subclass's own win)."""
    out: dict[str, tuple[str, ...]] = {}
    for klass in reversed(cls.__mro__):
        out.update(vars(klass).get("override_aliases", {}))
    return out


def _set_entry(node: dict, tp: Any, name: str, last: bool, descend, section: str,
               value: Any, key: str) -> dict:
    """A copy of the dict ``node`` (typed ``tp``, e.g. ``dict[str, RewardTermConfig]``) with
    entry ``name`` set to ``value`` (``last``) or changed by ``descend(child, value_type)``.

    Entries are the node's own (a task's reward terms, a term's params): an unknown name
    fails listing them. A dataclass entry given a scalar sets the entry's ``scalar_field``
    (``rewards.fall=-100`` is ``rewards.fall.weight=-100``)."""
    if name not in node:
        raise ConfigError(key, f"no entry {name!r} in {section}",
                          expected="one of " + (", ".join(node) or "(none)"),
                          suggestion=closest(name, list(node)))
    args = typing.get_args(tp) if typing.get_origin(tp) is dict else ()
    vt = args[1] if len(args) == 2 else Any
    child = node[name]
    if not last:
        return {**node, name: descend(child, vt)}
    scalar = getattr(type(child), "scalar_field", None)
    if dataclasses.is_dataclass(child) and scalar is not None and not isinstance(value, dict):
        fields = field_types(type(child))
        new_value = coerce(fields[scalar], value, f"{key}.{scalar}")
        try:
            return {**node, name: dataclasses.replace(child, **{scalar: new_value})}
        except (TypeError, ValueError) as exc:
            raise ConfigError(key, str(exc)) from exc
    return {**node, name: coerce(vt, value, key)}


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
