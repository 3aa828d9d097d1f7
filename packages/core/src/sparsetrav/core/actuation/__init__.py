"""Actuation: joint targets to applied torques, with battery and thermal limits.

The pipeline of one control step (filter, then per substep PD → zero offset →
DC-motor envelope scaled by ν_{t-1} → torque scale/bias → effort clip, then
battery and thermal updates) is :class:`ActuationPipeline`; each stage is a
small :class:`ActuatorLimitModel` with a frozen params dataclass whose defaults
are the paper's numbers. Robots supply a :class:`JointActuatorTable`. Plugins add
:class:`TorqueLimitModel` stages by name (``ActuationConfig.models``).
"""

from sparsetrav.core.actuation.base import DEFAULT_SIM_DT, ActuatorLimitModel, resolve_env_ids
from sparsetrav.core.actuation.battery import BatteryParams, BatterySagModel
from sparsetrav.core.actuation.dc_motor import DCMotorEnvelope, DCMotorParams
from sparsetrav.core.actuation.joint_table import JointActuatorTable
from sparsetrav.core.actuation.pd import PDController, PDParams
from sparsetrav.core.actuation.pipeline import ActuationConfig, ActuationPipeline
from sparsetrav.core.actuation.specs import ACTUATOR_MODEL_SPECS
from sparsetrav.core.actuation.target_filter import (
    FilterResult,
    JointTargetFilter,
    TargetFilterParams,
)
from sparsetrav.core.actuation.thermal import ThermalModel, ThermalParams
from sparsetrav.core.actuation.torque_error import ActuatorOffsets, ActuatorOffsetsParams
from sparsetrav.core.actuation.torque_limit import (
    BUILTIN_STAGES,
    TorqueLimitModel,
    selectable_models,
)

__all__ = [
    "ACTUATOR_MODEL_SPECS",
    "BUILTIN_STAGES",
    "DEFAULT_SIM_DT",
    "ActuationConfig",
    "ActuationPipeline",
    "ActuatorLimitModel",
    "ActuatorOffsets",
    "ActuatorOffsetsParams",
    "BatteryParams",
    "BatterySagModel",
    "DCMotorEnvelope",
    "DCMotorParams",
    "FilterResult",
    "JointActuatorTable",
    "JointTargetFilter",
    "PDController",
    "PDParams",
    "TargetFilterParams",
    "ThermalModel",
    "ThermalParams",
    "TorqueLimitModel",
    "resolve_env_ids",
    "selectable_models",
]
