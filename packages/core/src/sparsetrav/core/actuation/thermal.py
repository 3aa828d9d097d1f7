"""Actuator winding-temperature proxy (paper, "Actuator temperature model").

Each thermal joint carries a leaky integrator charged by the load ratio
``ρ = |τ| / τ_stall``::

    I_{j,t+1} = clip(I_{j,t} + dt * (ρ_{j,t} / T_ch - I_{j,t} / T_leak), 0, 1)

A sustained ρ settles at ``ρ T_leak / T_ch`` (continuous time; the explicit
update has the same fixed point), so ρ ≥ T_ch/T_leak = 0.2 saturates at 1. The
paper applies it to the 18 low-torque actuators; the joint table's
``thermal_mask`` says which. Other joints stay exactly 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from sparsetrav.core.actuation._checks import check_fields
from sparsetrav.core.actuation.base import ActuatorLimitModel, EnvIds, resolve_env_ids


@dataclass(frozen=True)
class ThermalParams:
    """Thermal-integrator constants (paper, table "Battery and actuator-temperature model").

    Attributes:
        enabled: when false the integrator stays at 0.
        tau_stall: load-ratio reference torque τ_stall, N·m. 40.
        t_charge: charge time constant T_ch, s. 1.
        t_leak: leak time constant T_leak, s. 5.
        derating: torque lost at I = 1, fraction in [0, 1): delivered torque ×
            (1 - derating · I) on thermal joints (a model extension, sysid effect
            ``thermal_derating``; the paper's model only observes I). 0.
    """

    enabled: bool = True
    tau_stall: float = 40.0
    t_charge: float = 1.0
    t_leak: float = 5.0
    derating: float = 0.0

    def __post_init__(self) -> None:
        check_fields(self, positive=("tau_stall", "t_charge", "t_leak"),
                     nonnegative=("derating",))
        if self.derating >= 1.0:
            raise ValueError(f"ThermalParams.derating must be < 1 (a fraction of torque), "
                             f"got {self.derating!r}")


class ThermalModel(ActuatorLimitModel):
    """Batched leaky integrators on the thermal joints.

    Attributes:
        state: ``(N, J)`` integrator I in [0, 1]; 0 on non-thermal joints.
        charge_gain: ``(N, J)`` 1/(N·m), dt / (T_ch τ_stall) on thermal joints, else 0
            (stored per env, not broadcast from ``(J,)``: broadcasting ops are slower).
        decay: ``1 - dt / T_leak`` per step.
        derating: ``(N, 1)`` per-env derating fraction (reset value ``params.derating``).
    """

    params_type = ThermalParams
    state_names = ("state",)
    per_env_parameter_names = ("derating",)
    nonnegative_parameters = frozenset(per_env_parameter_names)

    def _check_params(self, params: ThermalParams) -> None:
        if self.dt >= params.t_leak:
            raise ValueError(f"ThermalModel: dt ({self.dt} s) must be below t_leak "
                             f"({params.t_leak} s) for the explicit update to decay")

    def _allocate(self) -> None:
        self.state = self._zeros(self.num_envs, self.num_joints)
        self.charge_gain = self._zeros(self.num_envs, self.num_joints)
        self.derating = self._full((self.num_envs, 1), self.params.derating)

    def _refresh(self) -> None:
        p = self.params
        mask = self.joints.thermal_mask.to(self.dtype).expand_as(self.charge_gain)
        torch.mul(mask, self.dt / (p.t_charge * p.tau_stall), out=self.charge_gain)
        self.decay = 1.0 - self.dt / p.t_leak
        self._derating_any = bool((self.derating > 0).any())

    @property
    def derating_active(self) -> bool:
        """Whether the torque derating acts (enabled and some env's ``derating > 0``)."""
        return self.enabled and self._derating_any

    def reset(self, env_ids: EnvIds = None) -> None:
        self.state[resolve_env_ids(env_ids)] = 0.0

    def step(self, abs_torque: torch.Tensor) -> None:
        """Advance one ``dt`` with torque magnitudes ``|τ|`` ``(N, J)`` N·m. No-op if disabled."""
        if not self.enabled:
            return
        state = self.state
        state.mul_(self.decay).addcmul_(abs_torque, self.charge_gain)
        # I >= 0 holds by construction (decay > 0, ρ >= 0): only the top clip can bite.
        state.clamp_max_(1.0)
