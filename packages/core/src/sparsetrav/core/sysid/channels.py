"""Replay channels: the baseline (plus candidate effects) against what the log measured.

A channel turns B candidate parameter sets into B residual vectors over the
same rows (one row per sample and joint), so the finder can fit, cross-validate
and bootstrap without knowing the physics. Rows carry a time (for folds and
blocks) and a joint index (for the "unexplained" report).

* ``actuator``: torque predicted by the actuation pipeline from the commanded
  targets and the measured q, q̇ (battery factor from the measured voltage,
  thermal state replayed from the measured torques) minus the measured effort.
* ``battery``: voltage predicted by the battery model from the measured torques
  minus the measured voltage.
* ``dynamics`` (:mod:`.dynamics`): windows rolled out from measured states.

Optional channel attributes the finder reads: ``depends_on`` (channels whose
accepted effects are replayed as fixed values), ``load_from`` (channels whose
accepted effects feed this one's input: searched again with them fixed), ``gn_iterations`` and
``shared_jacobian`` (:func:`.fit.fit_many`), ``structure_residual`` (what the
structure tests see), ``row_names`` (rows that are not one per joint).
"""

from __future__ import annotations

import dataclasses
from collections import defaultdict
from collections.abc import Mapping, Sequence

import numpy as np
import torch

from sparsetrav.core.actuation import ActuationConfig, ActuationPipeline
from sparsetrav.core.actuation.thermal import ThermalModel
from sparsetrav.core.logs import RobotLog
from sparsetrav.core.sysid.effect import Effect
from sparsetrav.core.sysid.joint_effects import joint_terms

Values = Mapping[str, Mapping[str, float]]  # effect name -> param -> value

# Per-env parameters: written per env, so candidates that differ only here share a pass.
_PER_ENV = {("pd", "kp_scale"), ("pd", "kd_scale"), ("offsets", "torque_scale"),
            ("offsets", "torque_bias"), ("offsets", "zero_offset"), ("battery", "k_sag_scale"),
            ("thermal", "derating")}


def command_index(log: RobotLog) -> np.ndarray:
    """(T,) index of the command in force at each joint state (latest issued by t + dt/2)."""
    dt = float(np.median(np.diff(log.t))) if log.t.size > 1 else 0.02
    idx = np.searchsorted(log.cmd_t, log.t + 0.5 * dt, side="right") - 1
    return np.clip(idx, 0, log.cmd_t.size - 1)


def latency_substeps(cfg: ActuationConfig, effects: Mapping[str, Effect], values: Values
                     ) -> int | None:
    """The drives' latency in physics substeps when ``values`` hold a sub-step part
    (``extra["early_substeps"]``, :mod:`.actuation_effects`), else None (whole steps:
    the pipeline's own delay model)."""
    early = 0
    for name, params in values.items():
        key = effects[name].extra.get("early_substeps") if name in effects else None
        if key is not None:
            early += round(params.get(key, 0))
    if not early or cfg.delay.steps == 0:
        return None
    return max(cfg.substeps * cfg.delay.steps - early, 0)


def delayed_index(k: torch.Tensor, substep: int, latency: torch.Tensor, substeps: int,
                  ) -> torch.Tensor:
    """Index of the command in force at physics substep ``substep`` of control step ``k``
    for a latency of ``latency`` substeps (zero-order hold; the first one before the log)."""
    return torch.div(substeps * k + substep - latency, substeps, rounding_mode="floor").clamp(0)


def substep_torques(log: RobotLog, base: ActuationConfig, joints, latency: int | None = None,
                    configure=None) -> np.ndarray:
    """(T, substeps, J) |torque| per physics substep, estimated from the log.

    The log holds one torque per control step (the first substep's); a target
    step makes that one the largest of its step, so using it for all substeps
    over-predicts battery sag and heating. The within-step change is taken from
    the pipeline of ``base`` (``configure(pipeline)`` may write per-env fields) at
    states interpolated between samples and added to the measured torque, which
    stays the anchor. ``latency`` (substeps) replaces the config's whole-step delay.
    """
    t, j = log.q.shape
    n = base.substeps
    if latency is not None:
        base = dataclasses.replace(base, delay=dataclasses.replace(base.delay, steps=0))
    pipe = ActuationPipeline(base, num_envs=n, joints=joints)
    if configure is not None:
        configure(pipe)
    cmd = torch.from_numpy(log.cmd_q[command_index(log)])
    lag = torch.full((n,), 0 if latency is None else latency, dtype=torch.int64)
    q, qd = np.nan_to_num(log.q), np.nan_to_num(log.qd)
    # Cubic Hermite between samples from q and the measured q̇ at both ends: at a fast
    # target step (a kick) the state curves within the 20 ms, and a straight line put
    # the battery replay of an independent null log 0.06 V RMS off (noise 0.02 V).
    s = np.arange(n) / n
    h00, h10 = 2 * s ** 3 - 3 * s ** 2 + 1, s ** 3 - 2 * s ** 2 + s
    h01, h11 = -2 * s ** 3 + 3 * s ** 2, s ** 3 - s ** 2
    d00, d10 = 6 * s ** 2 - 6 * s, 3 * s ** 2 - 4 * s + 1
    d01, d11 = -6 * s ** 2 + 6 * s, 3 * s ** 2 - 2 * s
    dt = float(np.median(np.diff(log.t))) if t > 1 else base.control_dt
    col = lambda x: x[:, None]  # noqa: E731
    effort = np.nan_to_num(log.effort)
    out = np.zeros((t, n, j))
    for k in range(t):
        k1 = min(k + 1, t - 1)
        q0, q1, v0, v1 = q[k], q[k1], qd[k] * dt, qd[k1] * dt
        qs = torch.from_numpy(col(h00) * q0 + col(h10) * v0 + col(h01) * q1 + col(h11) * v1)
        qds = torch.from_numpy((col(d00) * q0 + col(d10) * v0 + col(d01) * q1
                                + col(d11) * v1) / dt)
        if latency is None:
            pipe.set_targets(cmd[k].expand(n, j))
        else:  # env i is substep i: each holds the command in force then
            pipe.set_targets(cmd[delayed_index(torch.full((n,), k), torch.arange(n), lag, n)])
        tau = pipe.torque(qs, qds).numpy()
        out[k] = np.abs(effort[k][None] + tau - tau[:1])
    return out


class Channel:
    """Base: ``rows`` residuals per candidate. Attributes: name, unit, times (R,), joint (R,)."""

    name = ""
    unit = ""
    times: np.ndarray
    joint: np.ndarray

    def residuals(self, candidates: Sequence[Values]) -> np.ndarray:
        """(B, R) residuals, one row per candidate."""
        raise NotImplementedError


class _ActuationChannel(Channel):
    def __init__(self, log: RobotLog, base: ActuationConfig, joints, effects: Mapping[str, Effect]):
        self.log, self.base, self.joints, self.effects = log, base, joints, effects

    def _config(self, values: Values) -> ActuationConfig:
        cfg = self.base
        for name, params in values.items():
            effect = self.effects[name]
            if effect.apply_actuation is not None:  # model-side effects: the dynamics channel
                cfg = effect.apply_actuation(cfg, effect.check(params))
        return cfg

    def _grouped(self, candidates: Sequence[Values]):
        """Configs grouped by their scalar (non-per-env) part; yields (indices, configs)."""
        groups: dict[object, list[int]] = defaultdict(list)
        configs = [self._config(v) for v in candidates]
        for i, c in enumerate(configs):
            neutral = c
            for section, field in _PER_ENV:
                sub = getattr(self.base, section)
                neutral = dataclasses.replace(neutral, **{section: dataclasses.replace(
                    getattr(neutral, section), **{field: getattr(sub, field)})})
            groups[neutral].append(i)
        for key, idx in groups.items():
            yield key, idx, [configs[i] for i in idx]

    def _set_per_env(self, pipeline: ActuationPipeline, configs: list[ActuationConfig],
                     values: Sequence[Values] | None = None) -> None:
        """Write the configs' per-env fields, then the per-joint effects of ``values``
        (one per config) into their joints' columns (:func:`.joint_effects.joint_terms`)."""
        models = {"pd": pipeline.pd, "offsets": pipeline.offsets, "battery": pipeline.battery,
                  "thermal": pipeline.thermal_model}
        terms = [joint_terms(self.effects, v) for v in values] if values is not None else []
        for section, field in _PER_ENV:
            column = torch.tensor([getattr(getattr(c, section), field) for c in configs],
                                  dtype=torch.float64)
            model = models[section]
            shape = model.per_env_parameters()[field].shape
            if len(shape) != 2:
                model.set_parameter(field, column)
                continue
            full = column.view(-1, 1).repeat(1, shape[1])
            for i, per in enumerate(terms):
                for sec, fld, combine, j, v in per:
                    if (sec, fld) == (section, field):
                        full[i, j] = full[i, j] * v if combine == "mul" else full[i, j] + v
            model.set_parameter(field, full)


class ActuatorChannel(_ActuationChannel):
    name, unit = "actuator", "N·m"
    # ν = V / V_nom: a fitted V_nom (battery_nominal) moves the torque envelope of the
    # saturated drives (an independent V_nom log named per-joint shoulder scales without).
    depends_on = ("battery",)

    def __init__(self, log, base, joints, effects):
        super().__init__(log, base, joints, effects)
        t, j = log.q.shape
        self.times = np.repeat(log.t, j)
        self.joint = np.tile(np.arange(j), t)
        self._cmd = torch.from_numpy(log.cmd_q[command_index(log)])
        self._q = torch.from_numpy(log.q)
        self._qd = torch.from_numpy(np.nan_to_num(log.qd))
        self._meas = np.nan_to_num(log.effort)
        self._nu = None
        if log.voltage.size:
            v = np.interp(log.t, log.battery_t, log.voltage)
            self._nu = torch.from_numpy(v)  # volts: ν = V / V_nom of the candidate's battery
        self._thermal = self._replay_thermal(base, joints, substep_torques(log, base, joints))

    @staticmethod
    def _replay_thermal(base, joints, torques: np.ndarray) -> torch.Tensor:
        """(T, J) thermal state I before each sample, stepped from the substep torques."""
        model = ThermalModel(base.thermal, num_envs=1, joints=joints, dt=base.dt)
        out = torch.zeros((torques.shape[0], torques.shape[2]), dtype=torch.float64)
        tau = torch.from_numpy(torques)
        for k in range(tau.shape[0]):
            out[k] = model.state[0]
            for i in range(base.substeps):
                model.step(tau[k, i:i + 1])
        return out

    def measured_of(self, joint: int) -> np.ndarray:
        """(T,) the measured series of ``joint`` (for plots)."""
        return self._meas[:, joint]

    def residuals(self, candidates: Sequence[Values]) -> np.ndarray:
        t, j = self.log.q.shape
        pred = np.zeros((len(candidates), t, j))
        for key, idx, configs in self._grouped(candidates):
            pipe = ActuationPipeline(key, num_envs=len(idx), joints=self.joints)
            self._set_per_env(pipe, configs, [candidates[i] for i in idx])
            n = len(idx)
            out = np.zeros((n, t, j))
            battery_on = pipe.battery.enabled and self._nu is not None
            for k in range(t):
                pipe.set_targets(self._cmd[k].expand(n, j))
                if battery_on:
                    pipe.battery.nu_prev.fill_(float(self._nu[k]) / key.battery.v_nom)
                pipe.thermal_model.state.copy_(self._thermal[k].expand(n, j))
                out[:, k] = pipe.torque(self._q[k].expand(n, j), self._qd[k].expand(n, j))
            pred[idx] = out
        return (pred - self._meas[None]).reshape(len(candidates), -1)


class BatteryChannel(_ActuationChannel):
    name, unit = "battery", "V"
    # The load comes from the drives: searched first on the baseline load (its V_nom sets
    # the drives' ν), then again with the effects accepted there (delay, per-joint
    # torque) as fixed values (finder: ``load_from``).
    load_from = ("actuator", "dynamics")

    def __init__(self, log, base, joints, effects):
        super().__init__(log, base, joints, effects)
        self._v = np.interp(log.t, log.battery_t, log.voltage)
        self.times = log.t.copy()
        self.joint = np.full(log.t.size, -1)
        self._loads: dict = {}  # actuation part of a candidate -> (T * substeps,) load

    def _load_of(self, cfg: ActuationConfig, values: Values) -> np.ndarray:
        """Summed |torque| per substep under the actuation effects in ``values`` (the ones
        accepted on the channels this one depends on: a delay moves the within-step load)."""
        terms = tuple(joint_terms(self.effects, values))
        latency = latency_substeps(cfg, self.effects, values)
        key = (dataclasses.replace(cfg, battery=self.base.battery), terms, latency)
        if key not in self._loads:
            def configure(pipe):
                if terms:
                    self._set_per_env(pipe, [key[0]] * pipe.num_envs,
                                      [values] * pipe.num_envs)
            self._loads[key] = substep_torques(self.log, key[0], self.joints, latency,
                                               configure).sum(2).reshape(-1)
        return self._loads[key]

    def measured_of(self, joint: int) -> np.ndarray:
        return self._v

    def residuals(self, candidates: Sequence[Values]) -> np.ndarray:
        """Voltage residuals; every battery constant may differ per candidate.

        ``BatterySagModel.step`` is ``V <- V + (dt / T_rec) (clip(V_nom - k S, V_min,
        V_nom) - V)``: the clipped target depends on the load alone, so V is a
        first-order linear filter of it, evaluated here for all candidates at once
        (``lfilter``; equal to stepping the class to rounding, tested).
        """
        from scipy.signal import lfilter

        t, n = self.log.t.size, self.base.substeps
        out = np.zeros((len(candidates), t))
        for b, values in enumerate(candidates):
            cfg = self._config(values)
            load = self._load_of(cfg, values)  # (T * substeps,) in step order
            p = cfg.battery
            if not p.enabled:
                out[b] = self._v[0] - self._v
                continue
            target = np.clip(p.v_nom - p.k_sag * p.k_sag_scale * load, p.v_min, p.v_nom)
            alpha = cfg.dt / p.t_rec
            # y_i = (1 - a) y_{i-1} + a x_i with y_{-1} = V_0 (a log starts mid-run: from
            # its first reading); y_i is the voltage after step i.
            y, _ = lfilter([alpha], [1.0, alpha - 1.0], target, zi=[(1.0 - alpha) * self._v[0]])
            volts = np.concatenate([[self._v[0]], y[:-1]])
            out[b] = volts[::n][:t] - self._v
        return out
