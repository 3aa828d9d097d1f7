"""The effect library: effects found through the plugin registry (kind ``effect``)."""

from __future__ import annotations

from collections.abc import Iterable

from sparsetrav.core.plugins import EffectSpec
from sparsetrav.core.sysid.effect import Effect


def effect_specs(effects: Iterable[Effect]) -> list[EffectSpec]:
    """EffectSpecs whose factory returns the :class:`Effect` (``spec.build()``)."""
    return [EffectSpec(name=e.name, summary=e.summary, factory=(lambda e=e: e)) for e in effects]


def load_library(registry=None) -> dict[str, Effect]:
    """Every registered effect by name (core's actuation effects, perception's lidar effects)."""
    from sparsetrav.core.plugins import get_registry

    registry = registry or get_registry()
    out: dict[str, Effect] = {}
    for name in registry.names("effect"):
        effect = registry.get("effect", name).build()
        if not isinstance(effect, Effect):
            raise TypeError(f"effect plugin {name!r} built a {type(effect).__name__}; "
                            "sparsetrav.core.sysid.effect.Effect is expected")
        out[name] = effect
    return out
