"""The actuation pipeline's built-in stages as plugin specs (the core plugin registers
this list; the pipeline places these models itself, see ``torque_limit.BUILTIN_STAGES``).

Each spec's ``factory`` is the model class. Building one needs more than its
params: ``spec.factory(params, num_envs=N, joints=table, dt=dt, device=...,
dtype=...)``; ``Spec.build(config)`` alone cannot, as it passes only the params.
"""

from __future__ import annotations

from sparsetrav.core.actuation.battery import BatteryParams, BatterySagModel
from sparsetrav.core.actuation.dc_motor import DCMotorEnvelope, DCMotorParams
from sparsetrav.core.actuation.delay import ActuationDelay, ActuationDelayParams
from sparsetrav.core.actuation.pd import PDController, PDParams
from sparsetrav.core.actuation.target_filter import JointTargetFilter, TargetFilterParams
from sparsetrav.core.actuation.thermal import ThermalModel, ThermalParams
from sparsetrav.core.actuation.torque_error import ActuatorOffsets, ActuatorOffsetsParams
from sparsetrav.core.plugins.specs import ActuatorModelSpec

ACTUATOR_MODEL_SPECS: list[ActuatorModelSpec] = [
    ActuatorModelSpec(
        name="pd",
        summary="PD position control tau = kp (q* - q) - kd qd, per-env gain scales",
        config=PDParams,
        factory=PDController,
    ),
    ActuatorModelSpec(
        name="dc_motor",
        summary="DC-motor torque-speed envelope scaled by battery factor nu, effort clip",
        config=DCMotorParams,
        factory=DCMotorEnvelope,
    ),
    ActuatorModelSpec(
        name="battery_sag",
        summary="battery voltage sag: first-order lag toward V_nom - k_sag sum|tau|",
        config=BatteryParams,
        factory=BatterySagModel,
    ),
    ActuatorModelSpec(
        name="thermal",
        summary="leaky winding-temperature integrator on the low-torque actuators",
        config=ThermalParams,
        factory=ThermalModel,
    ),
    ActuatorModelSpec(
        name="target_filter",
        summary="soft-band clip of joint targets; clipped magnitude for the reward",
        config=TargetFilterParams,
        factory=JointTargetFilter,
    ),
    ActuatorModelSpec(
        name="actuator_offsets",
        summary="per-joint torque scale and bias, motor zero offset (reset DR)",
        config=ActuatorOffsetsParams,
        factory=ActuatorOffsets,
    ),
    ActuatorModelSpec(
        name="actuation_delay",
        summary="targets reach the drives whole control steps late (model extension, 0 steps)",
        config=ActuationDelayParams,
        factory=ActuationDelay,
    ),
]
