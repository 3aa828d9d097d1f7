"""The actuation pipeline of one control step (DESIGN, "Data flow of one control step").

Call order, per control step (50 Hz) and per physics substep (200 Hz)::

    result = pipeline.set_targets(targets)      # once: soft-band filter, latch targets
    for _ in range(config.substeps):            # 4 times
        tau = pipeline.torque(q, qd)            # PD -> errors -> envelope(ν_{t-1}) -> effort
        ...write tau to the backend, step physics...
    pipeline.reset(env_ids)                     # for envs that terminated

``torque`` runs, all batched over ``(N, J)``:

1. PD on the measured position ``q + δ`` (zero offset) toward the latched targets;
2. the DC-motor envelope with the battery factor ν_{t-1};
3. torque scale and bias ``s τ + b``, then the thermal derating ``× (1 - k I)``
   (a model extension, off at its neutral ``k = 0``);
4. the torque-limit models named in ``config.models`` (plugins; see
   :mod:`sparsetrav.core.actuation.torque_limit`), in order;
5. the effort clip ±effort_limit (always on: the actuator's range);
6. battery and thermal steps from the applied torque.

Everything is preallocated; the hot path has no Python loop over envs or joints.
Tensors handed out (``torque``'s return value, :class:`FilterResult`, the
privileged state ``voltage`` / ``thermal``) are live buffers, overwritten by the
next call: clone to keep.
Per-env parameters are written through the models (``pipeline.models[name]``),
between steps.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import torch

from sparsetrav.core.actuation.base import (
    DEFAULT_SIM_DT,
    ActuatorLimitModel,
    EnvIds,
    resolve_env_ids,
)
from sparsetrav.core.actuation.battery import BatteryParams, BatterySagModel
from sparsetrav.core.actuation.dc_motor import DCMotorEnvelope, DCMotorParams
from sparsetrav.core.actuation.delay import ActuationDelay, ActuationDelayParams
from sparsetrav.core.actuation.joint_table import JointActuatorTable
from sparsetrav.core.actuation.pd import PDController, PDParams
from sparsetrav.core.actuation.target_filter import (
    FilterResult,
    JointTargetFilter,
    TargetFilterParams,
)
from sparsetrav.core.actuation.thermal import ThermalModel, ThermalParams
from sparsetrav.core.actuation.torque_error import ActuatorOffsets, ActuatorOffsetsParams
from sparsetrav.core.actuation.torque_limit import build_torque_limits
from sparsetrav.core.plugins import Registry


@dataclass(frozen=True)
class ActuationConfig:
    """Actuation settings, one params dataclass per model (each with ``enabled``).

    Attributes:
        dt: physics step, s. 0.005 (200 Hz; our choice, the paper only says the
            battery and thermal models step "at the simulation rate").
        substeps: physics steps per control step. 4 (50 Hz policy).
        pd, dc_motor, battery, thermal, target_filter, offsets: model params.
        delay: actuation delay (a model extension; neutral ``steps=0``).
        models: registered torque-limit models (``actuator_model`` plugins) added
            after the built-in limits, by name, in order. Empty: none.
        model_overrides: ``"<model>.<field>=<value>"`` on those models' params.
    """

    dt: float = DEFAULT_SIM_DT
    substeps: int = 4
    pd: PDParams = field(default_factory=PDParams)
    dc_motor: DCMotorParams = field(default_factory=DCMotorParams)
    battery: BatteryParams = field(default_factory=BatteryParams)
    thermal: ThermalParams = field(default_factory=ThermalParams)
    target_filter: TargetFilterParams = field(default_factory=TargetFilterParams)
    offsets: ActuatorOffsetsParams = field(default_factory=ActuatorOffsetsParams)
    delay: ActuationDelayParams = field(default_factory=ActuationDelayParams)
    models: tuple[str, ...] = ()
    model_overrides: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not (isinstance(self.dt, int | float) and self.dt > 0):
            raise ValueError(f"ActuationConfig.dt must be > 0 s, got {self.dt!r}")
        if isinstance(self.substeps, bool) or not isinstance(self.substeps, int) or (
            self.substeps < 1
        ):
            raise ValueError(f"ActuationConfig.substeps must be an int >= 1, got {self.substeps!r}")
        for name in ("models", "model_overrides"):
            value = getattr(self, name)
            if not (isinstance(value, tuple) and all(isinstance(v, str) for v in value)):
                raise TypeError(f"ActuationConfig.{name} must be a tuple of str, got {value!r}")

    @property
    def control_dt(self) -> float:
        """Control period, s: ``dt * substeps`` (0.02 s)."""
        return self.dt * self.substeps

    def all_disabled(self) -> ActuationConfig:
        """This config with every model switched off (plain PD + effort clip)."""
        changes = {
            f.name: dataclasses.replace(getattr(self, f.name), enabled=False)
            for f in dataclasses.fields(self)
            if f.name not in ("dt", "substeps", "models", "model_overrides")
        }
        return dataclasses.replace(self, **changes, models=(), model_overrides=())


class ActuationPipeline:
    """Batched targets → torques, with battery and thermal state.

    Attributes:
        config: the :class:`ActuationConfig`.
        joints: joint table on the pipeline's device and dtype.
        pd, dc_motor, battery, thermal_model, target_filter, offsets: the models.
        models: the same by spec name (``pd``, ``dc_motor``, ``battery_sag``,
            ``thermal``, ``target_filter``, ``actuator_offsets``, ``actuation_delay``),
            then the torque-limit models of ``config.models``.
        torque_limits: the torque-limit models of ``config.models``, in order.
        targets: ``(N, J)`` rad, filtered targets latched by :meth:`set_targets`
            (the default pose until the first call, and after reset).
        desired_torque: ``(N, J)`` N·m, PD output before any limit (last substep).
        applied_torque: ``(N, J)`` N·m, what :meth:`torque` returned last.
        abs_torque: ``(N, J)`` N·m, ``|applied_torque|``.
    """

    def __init__(
        self,
        config: ActuationConfig | None = None,
        *,
        num_envs: int,
        joints: JointActuatorTable,
        device: torch.device | str | None = None,
        dtype: torch.dtype = torch.float64,
        registry: Registry | None = None,
    ) -> None:
        """``registry`` resolves ``config.models`` (default: the process-wide one)."""
        self.config = config = ActuationConfig() if config is None else config
        if not isinstance(config, ActuationConfig):
            raise TypeError(
                f"ActuationPipeline needs an ActuationConfig, got {type(config).__name__}"
            )
        common = dict(num_envs=num_envs, joints=joints, dt=config.dt, device=device, dtype=dtype)
        self.pd = PDController(config.pd, **common)
        self.dc_motor = DCMotorEnvelope(config.dc_motor, **common)
        self.battery = BatterySagModel(config.battery, **common)
        self.thermal_model = ThermalModel(config.thermal, **common)
        self.target_filter = JointTargetFilter(config.target_filter, **common)
        self.offsets = ActuatorOffsets(config.offsets, **common)
        self.delay = ActuationDelay(config.delay, **common)
        self.models: dict[str, ActuatorLimitModel] = {
            "pd": self.pd,
            "dc_motor": self.dc_motor,
            "battery_sag": self.battery,
            "thermal": self.thermal_model,
            "target_filter": self.target_filter,
            "actuator_offsets": self.offsets,
            "actuation_delay": self.delay,
        }
        self.torque_limits = list(build_torque_limits(config.models, config.model_overrides,
                                                      registry, **common).values())
        self.models.update(zip(config.models, self.torque_limits, strict=True))
        self.joints = self.pd.joints
        self.num_envs = num_envs
        self.num_joints = self.joints.num_joints
        self.device = self.pd.device
        self.dtype = dtype
        self._shape = (num_envs, self.num_joints)
        n, j = self._shape
        zeros = lambda: torch.zeros((n, j), device=self.device, dtype=dtype)  # noqa: E731
        self.targets = self.joints.default_pos.expand(n, j).clone()
        self.desired_torque = zeros()
        self.applied_torque = zeros()
        self.abs_torque = zeros()
        self._derate = zeros()  # scratch of the thermal derating factor
        self._seen_target = zeros()  # targets - δ, latched per control step
        self._latched_version = -1
        self._latch()

    # -- privileged state (live tensors, except the ν's, computed on read) -------

    @property
    def voltage(self) -> torch.Tensor:
        """``(N,)`` V, battery voltage V_t after the latest substep."""
        return self.battery.voltage

    @property
    def nu(self) -> torch.Tensor:
        """``(N,)`` battery factor ν_t = V_t / V_nom (a new tensor)."""
        return self.battery.nu

    @property
    def nu_prev(self) -> torch.Tensor:
        """``(N,)`` ν_{t-1}, the factor the next substep's envelope uses (live)."""
        return self.battery.nu_prev

    @property
    def thermal(self) -> torch.Tensor:
        """``(N, J)`` thermal integrator I in [0, 1] (0 on non-thermal joints)."""
        return self.thermal_model.state

    # -- the step ----------------------------------------------------------------

    def _check(self, name: str, value: torch.Tensor) -> None:
        if value.shape != self._shape:
            raise ValueError(f"ActuationPipeline: {name} has shape {tuple(value.shape)}, expected "
                             f"(num_envs, num_joints) = {self._shape}")

    def set_targets(self, targets: torch.Tensor) -> FilterResult:
        """Filter and latch joint targets ``(N, J)`` rad, once per control step.

        The caller maps the policy's actions to all J joints first (e.g. the
        PM-01's held head yaw gets its default). Returns the filter's result;
        its ``penalty`` ``(N,)`` is the "Filter clipping" reward term input.
        """
        self._check("targets", targets)
        result = self.target_filter.apply(targets)
        if self.delay.active:  # the drives act on older targets (a model extension)
            self.targets.copy_(self.delay.push(result.targets))
        else:
            self.targets.copy_(result.targets)
        self._latch()
        return result

    def _latch(self) -> None:
        # kp (q* - (q + δ)) = kp ((q* - δ) - q): q* - δ is fixed for a control step, so it
        # is formed once here, not every substep. A write to δ in between bumps the
        # offsets model's version, which `torque` checks, so this never goes stale.
        offsets = self.offsets
        if offsets.enabled:
            torch.sub(self.targets, offsets.zero_offset, out=self._seen_target)
        else:
            self._seen_target.copy_(self.targets)
        self._latched_version = offsets.version

    def torque(
        self, q: torch.Tensor, qd: torch.Tensor, out: torch.Tensor | None = None
    ) -> torch.Tensor:
        """Applied torque ``(N, J)`` N·m for positions ``q`` (rad) and velocities ``qd`` (rad/s).

        Call once per physics substep; steps the battery and thermal models.
        ``out`` (e.g. a view of the backend's ctrl) receives a copy if given.
        """
        if q.shape != self._shape or qd.shape != self._shape:
            self._check("q", q)
            self._check("qd", qd)
        pd, offsets, dc_motor, battery = self.pd, self.offsets, self.dc_motor, self.battery
        if self._latched_version != offsets.version:
            self._latch()
        tau = self.applied_torque

        # kp ((q* - δ) - q) - kd qd: the PD on the encoder's reading q + δ.
        desired = pd.compute(self._seen_target, q, qd, out=self.desired_torque)
        if dc_motor.enabled:
            lower, upper = dc_motor.bounds(qd, battery.nu_prev_column)
            torch.clamp(desired, lower, upper, out=tau)
        else:
            tau.copy_(desired)
        offsets.apply_torque_error(tau)  # s τ + b; no-op when disabled
        thermal = self.thermal_model
        if thermal.derating_active:  # hot windings deliver less torque (a model extension)
            torch.mul(thermal.state, thermal.derating, out=self._derate)
            tau.mul_(self._derate.neg_().add_(1.0))
        for model in self.torque_limits:
            if model.enabled:
                model.limit(tau, q, qd)
        dc_motor.clip_effort(tau)

        abs_tau = torch.abs(tau, out=self.abs_torque)
        if battery.enabled:
            battery.step(torch.sum(abs_tau, dim=1, out=battery.summed_torque))
        self.thermal_model.step(abs_tau)
        if out is not None:
            return out.copy_(tau)
        return tau

    def reset(self, env_ids: EnvIds = None) -> None:
        """Reset battery and thermal state and targets (to the default pose) of ``env_ids``.

        Per-env parameters (DR draws) are kept; the reset event redraws them.
        """
        for model in self.models.values():
            model.reset(env_ids)
        self.targets[resolve_env_ids(env_ids)] = self.joints.default_pos
        self._latch()
