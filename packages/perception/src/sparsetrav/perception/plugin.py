"""sparsetrav plugin of the perception package: the E1R lidar and the student's encoders."""

from __future__ import annotations

from sparsetrav.core.plugins import EncoderSpec, SensorSpec, hookimpl
from sparsetrav.perception.encoders.specs import ENCODER_SPECS
from sparsetrav.perception.lidar.specs import LIDAR_SENSOR_SPECS


@hookimpl
def register_sensors() -> list[SensorSpec]:
    return list(LIDAR_SENSOR_SPECS)


@hookimpl
def register_encoders() -> list[EncoderSpec]:
    return list(ENCODER_SPECS)


@hookimpl
def register_effects() -> list:
    """The lidar effects of the sysid library (see ``sparsetrav.perception.effects``)."""
    from sparsetrav.core.sysid.library import effect_specs
    from sparsetrav.perception.effects.library import LIDAR_EFFECTS

    return effect_specs(LIDAR_EFFECTS)
