"""What sparsetrav-core itself registers: the actuator-limit models and the actuation effects."""

from __future__ import annotations

from sparsetrav.core.actuation.specs import ACTUATOR_MODEL_SPECS
from sparsetrav.core.plugins import ActuatorModelSpec, EffectSpec, hookimpl


@hookimpl
def register_actuator_models() -> list[ActuatorModelSpec]:
    return list(ACTUATOR_MODEL_SPECS)


@hookimpl
def register_effects() -> list[EffectSpec]:
    from sparsetrav.core.sysid.actuation_effects import ACTUATION_EFFECTS
    from sparsetrav.core.sysid.library import effect_specs

    return effect_specs(ACTUATION_EFFECTS)
