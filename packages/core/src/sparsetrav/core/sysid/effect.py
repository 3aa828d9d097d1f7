"""What a sysid effect is: named parameters with a neutral value and bounds, on one channel.

An effect is a real model extension: ``apply_actuation`` / ``apply_model``
write its values into the same model classes the simulator runs (the
actuation pipeline's params dataclasses, MuJoCo model fields, the lidar noise
models), so a fitted effect is used as is by ``train`` / ``evaluate`` /
``render`` through a model-extension file. At its neutral values an effect
changes nothing (tested: bit-identical baseline).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class EffectParam:
    """One fitted parameter.

    Attributes:
        name: key in the model extension and in ``summary.json``.
        neutral: the value that reproduces the baseline exactly.
        low, high: bounds of the fit (and of accepted extension files).
        unit: for reports.
        integer: fitted by exhaustive search over the integers in [low, high].
        resolution: the smallest departure from neutral worth a name: below it the
            replay itself (sampled torques, sensor bias) is as wrong as the effect.
        fd_step: absolute finite-difference step of the fit, or None for a fixed share of
            the bounds. Monte-Carlo channels (lidar rates) need steps that flip many draws.
    """

    name: str
    neutral: float
    low: float
    high: float
    unit: str = ""
    integer: bool = False
    resolution: float = 0.0
    fd_step: float | None = None

    def __post_init__(self) -> None:
        if not self.low <= self.neutral <= self.high:
            raise ValueError(f"EffectParam {self.name!r}: neutral {self.neutral} outside "
                             f"[{self.low}, {self.high}]")


@dataclass(frozen=True)
class Effect:
    """A named model extension on one replay channel.

    Attributes:
        name: stable identifier (``battery_sag``, ``lidar_range_bias``, ...).
        channel: the replay channel whose residual it explains (``actuator``,
            ``battery``, ``dynamics``, ``lidar``).
        summary: one line for reports.
        params: its parameters.
        apply_actuation: ``(ActuationConfig, values) -> ActuationConfig`` or None.
        apply_model: ``(mujoco.MjModel, values, dof_ids) -> None`` (in place) or None.
        apply_lidar: ``(lidar model config, values) -> config`` or None (perception).
    """

    name: str
    channel: str
    summary: str
    params: tuple[EffectParam, ...]
    apply_actuation: Callable[[Any, Mapping[str, float]], Any] | None = None
    apply_model: Callable[[Any, Mapping[str, float], Any], None] | None = None
    apply_lidar: Callable[[Any, Mapping[str, float]], Any] | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)

    def relevant(self, values: Mapping[str, float]) -> bool:
        """Whether some parameter departs from neutral by at least its resolution."""
        return any(abs(float(values[p.name]) - p.neutral) >= p.resolution for p in self.params)

    @property
    def param_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.params)

    def neutral(self) -> dict[str, float]:
        return {p.name: p.neutral for p in self.params}

    def check(self, values: Mapping[str, float]) -> dict[str, float]:
        """``values`` completed with neutrals, checked against names and bounds."""
        unknown = sorted(set(values) - set(self.param_names))
        if unknown:
            raise ValueError(f"effect {self.name!r}: unknown parameter(s) {unknown}; it has "
                             f"{list(self.param_names)}")
        out = self.neutral()
        for p in self.params:
            if p.name not in values:
                continue
            v = float(values[p.name])
            if not math.isfinite(v) or not p.low <= v <= p.high:
                raise ValueError(f"effect {self.name!r}: {p.name}={values[p.name]!r} is outside "
                                 f"its bounds [{p.low}, {p.high}] {p.unit}".rstrip())
            out[p.name] = round(v) if p.integer else v
        return out


def replace_in(config: Any, section: str, **changes: Any) -> Any:
    """``config`` with ``config.<section>`` replaced by a copy carrying ``changes``."""
    return dataclasses.replace(config, **{
        section: dataclasses.replace(getattr(config, section), **changes)})
