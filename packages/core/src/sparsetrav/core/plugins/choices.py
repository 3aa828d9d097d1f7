"""Checking a config field that names a registered item (an encoder, a sensor, ...)."""

from __future__ import annotations

from sparsetrav.core.plugins.registry import Registry, get_registry


def check_registered(kind: str, name: str, field: str, registry: Registry | None = None) -> None:
    """Raise ``ValueError`` (one line: the field, the name, the registered names) unless
    ``name`` is registered as ``kind``."""
    names = (registry or get_registry()).names(kind)
    if name not in names:
        raise ValueError(f"{field}={name!r}: no {kind} of that name is registered; registered: "
                         f"{', '.join(names) or 'none'} (`sparsetrav plugins --kind {kind}`)")
