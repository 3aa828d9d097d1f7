"""The built-in encoder specs, and building any registered encoder by name.

``ENCODER_SPECS`` is what perception's plugin registers (``perception/plugin.py``).
``build_encoder`` looks the name up in the plugin registry, so an encoder that
another distribution registers is built the same way as these. The contract an
encoder's factory meets: it returns an ``nn.Module`` with an int ``feature_dim``
(F) and a bool ``uses_proprio`` whose ``forward(grid (B, A, E, 4), proprio (B, P))``
gives ``(B, F)`` (see :class:`~sparsetrav.perception.encoders.grid.GridEncoder`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from torch import nn

from sparsetrav.core.plugins import EncoderSpec, Registry, get_registry
from sparsetrav.perception.encoders.ame2 import Ame2Encoder, Ame2EncoderConfig
from sparsetrav.perception.encoders.blind import BlindEncoder, BlindEncoderConfig
from sparsetrav.perception.encoders.cnn import CnnEncoder, CnnEncoderConfig
from sparsetrav.perception.encoders.mlp import MlpEncoder, MlpEncoderConfig

ENCODER_SPECS: list[EncoderSpec] = [
    EncoderSpec(
        name="ame2",
        summary="AME-2 attention encoder on the lidar grid: per-node conv features, "
                "proprio-conditioned multi-head attention pooling (13.8k params)",
        config=Ame2EncoderConfig, factory=Ame2Encoder),
    EncoderSpec(
        name="cnn",
        summary="CNN over the lidar grid, 3 convs + linear (108k params; ablation)",
        config=CnnEncoderConfig, factory=CnnEncoder),
    EncoderSpec(
        name="mlp",
        summary="MLP over the flattened 36x35 lidar grid (1.29M params; ablation)",
        config=MlpEncoderConfig, factory=MlpEncoder),
    EncoderSpec(
        name="blind",
        summary="no perception, zero-width feature (blind ablation)",
        config=BlindEncoderConfig, factory=BlindEncoder),
]


def encoder_spec(name: str, registry: Registry | None = None) -> EncoderSpec:
    """The registered encoder ``name``; ``KeyError`` (one line) lists the registered ones."""
    return (registry or get_registry()).get(EncoderSpec.KIND, name)


def build_encoder(name: str, overrides: Mapping[str, Any] | None = None,
                  registry: Registry | None = None, **context: Any) -> nn.Module:
    """Build encoder ``name`` from its default config, ``overrides`` and ``context``.

    ``overrides`` are user settings (unknown keys raise). ``context`` carries
    what the caller knows about the inputs (``grid_shape``, ``proprio_dim``) and
    is applied only to fields the config has, so one call fits every encoder.
    """
    spec = encoder_spec(name, registry)
    cfg = spec.default_config()
    if cfg is None:
        raise TypeError(f"encoder {name!r} has no config dataclass; its spec needs config=")
    names = {f.name for f in dataclasses.fields(cfg)}
    unknown = set(overrides or {}) - names
    if unknown:
        raise TypeError(f"encoder {name!r} has no config fields {sorted(unknown)}; "
                        f"it has {sorted(names)}")
    values = {k: v for k, v in context.items() if k in names}
    for key, value in (overrides or {}).items():
        # YAML gives lists; the configs hold tuples (frozen, hashable).
        values[key] = tuple(value) if isinstance(value, list) else value
    encoder = spec.build(dataclasses.replace(cfg, **values))
    feature_dim, uses_proprio = (getattr(encoder, a, None) for a in ("feature_dim", "uses_proprio"))
    if not (isinstance(encoder, nn.Module) and isinstance(feature_dim, int)
            and isinstance(uses_proprio, bool)):
        raise TypeError(f"encoder {name!r} built a {type(encoder).__name__}; an encoder is an "
                        "nn.Module with an int feature_dim and a bool uses_proprio")
    return encoder
