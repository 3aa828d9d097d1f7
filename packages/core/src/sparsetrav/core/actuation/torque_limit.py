"""Torque-limit models chosen by name: the pipeline stage that plugins fill.

The pipeline's own stages (PD, DC-motor envelope, battery sag, thermal, target
filter, offsets, delay: :data:`BUILTIN_STAGES`) sit at fixed places in the chain
and are set through their params in :class:`~sparsetrav.core.actuation.ActuationConfig`.
Any other registered ``actuator_model`` is a :class:`TorqueLimitModel`: named in
``ActuationConfig.models`` (for an env: ``env.actuator_models``, or
``--actuator-model`` of ``train`` / ``distill`` / ``env rollout``), it is built
from its spec and, every physics substep, edits the torque in place after the
built-in limits and before the effort clip, in the order named.

Its params come from the spec's ``config`` dataclass (which has an ``enabled``
field, like every actuator model), changed by ``ActuationConfig.model_overrides``
entries ``"<name>.<field>=<value>"``.
"""

from __future__ import annotations

import abc
from collections.abc import Iterable
from typing import Any

import torch

from sparsetrav.core.actuation.base import ActuatorLimitModel
from sparsetrav.core.actuation.specs import ACTUATOR_MODEL_SPECS
from sparsetrav.core.config import ConfigError, apply_overrides
from sparsetrav.core.plugins import ActuatorModelSpec, Registry, get_registry

BUILTIN_STAGES = tuple(spec.name for spec in ACTUATOR_MODEL_SPECS)
"""The pipeline's fixed stages (``ActuationPipeline.models`` keys), registered by core's
plugin; not selectable by name."""


class TorqueLimitModel(ActuatorLimitModel):
    """An actuator-limit model that acts on the torque of every physics substep.

    Subclasses implement :meth:`limit` (and, as every model, ``_allocate``,
    ``_refresh`` and ``reset``); the pipeline skips a disabled one.
    """

    @abc.abstractmethod
    def limit(self, tau: torch.Tensor, q: torch.Tensor, qd: torch.Tensor) -> None:
        """Edit ``tau`` ``(N, J)`` [N·m] in place; ``q`` [rad], ``qd`` [rad/s] are ``(N, J)``."""


def selectable_models(registry: Registry | None = None) -> list[str]:
    """Registered actuator models that ``models`` / ``env.actuator_models`` may name."""
    registry = registry or get_registry()
    return [n for n in registry.names(ActuatorModelSpec.KIND) if n not in BUILTIN_STAGES]


def check_model_names(names: Iterable[str], field: str, registry: Registry | None = None) -> None:
    """Raise ``ValueError`` (one line, naming ``field`` and the choices) on a name that
    is not a selectable registered actuator model, or is given twice."""
    names = list(names)
    if not names:
        return
    choices = selectable_models(registry)
    for name in names:
        if name in BUILTIN_STAGES:
            raise ValueError(f"{field}: {name!r} is a built-in stage of the actuation pipeline "
                             f"(set its params instead); registered models to add: "
                             f"{', '.join(choices) or 'none'}")
        if name not in choices:
            raise ValueError(f"{field}: no actuator model named {name!r}; registered: "
                             f"{', '.join(choices) or 'none'} (`sparsetrav plugins "
                             "--kind actuator_model`)")
    if len(set(names)) != len(names):
        raise ValueError(f"{field}={names}: a model may be named once")


def _params(spec: Any, name: str, overrides: list[str]) -> Any:
    config = spec.default_config()
    if config is None:
        raise TypeError(f"actuator model {name!r} has no config dataclass; its spec needs "
                        "config= (a frozen dataclass with an 'enabled' field)")
    try:
        return apply_overrides(config, overrides, prefix=f"{name}.")
    except ConfigError as exc:
        raise ValueError(f"actuator model overrides: {exc}") from exc


def build_torque_limits(models: tuple[str, ...], model_overrides: tuple[str, ...],
                        registry: Registry | None = None, **common: Any
                        ) -> dict[str, TorqueLimitModel]:
    """The named models, in order, built with ``common`` (``num_envs``, ``joints``,
    ``dt``, ``device``, ``dtype``) and their params with ``model_overrides`` applied."""
    if not models:
        if model_overrides:
            raise ValueError(f"actuator model overrides {list(model_overrides)} but no model "
                             "is named (ActuationConfig.models / env.actuator_models is empty)")
        return {}
    registry = registry or get_registry()
    check_model_names(models, "ActuationConfig.models", registry)
    per_model: dict[str, list[str]] = {name: [] for name in models}
    for text in model_overrides:
        name, dot, rest = text.partition(".")
        if not dot or name not in per_model:
            raise ValueError(f"actuator model overrides: {text!r} must read "
                             f"<model>.<field>=<value> with <model> one of {list(models)}")
        per_model[name].append(rest)
    built: dict[str, TorqueLimitModel] = {}
    for name in models:
        spec = registry.get(ActuatorModelSpec.KIND, name)
        if spec.factory is None:
            raise TypeError(f"actuator model {name!r} has no factory to build from")
        model = spec.factory(_params(spec, name, per_model[name]), **common)
        if not isinstance(model, TorqueLimitModel):
            raise TypeError(f"actuator model {name!r} built a {type(model).__name__}; a model "
                            "added by name must be a sparsetrav.core.actuation.TorqueLimitModel")
        built[name] = model
    return built
