"""The generator's drives and battery, written from the paper's equations and the vendor facts.

Battery (paper, "Battery voltage model"): with S_t = Σ_j |τ_j,t| at the physics
rate, ``V_{t+1} = V_t + dt / T_rec (clip(V_nom - k_sag S_t, V_min, V_nom) - V_t)``;
the torque envelope of step t uses ν_{t-1} = V_{t-1} / V_nom.

Drive j at a physics step: PD on what its encoder reads (``q + zero``, seen
through a backlash play of half-width ``backlash``) toward the target in force
``latency`` seconds ago, then the DC-motor line through (0, ν τ_s) and
(ν ω0, 0) (capped by the effort limit in the braking quadrant), then the
drive's own error ``scale τ + bias``, then ± the effort limit.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import vendor


@dataclass
class Battery:
    """The paper's battery with its four constants (defaults: the paper's table)."""

    v_nom: float = 51.0
    v_min: float = 30.0
    k_sag: float = 0.0375
    t_rec: float = 0.1
    dt: float = vendor.PHYSICS_DT
    v: float = field(init=False)
    v_prev: float = field(init=False)

    def __post_init__(self) -> None:
        self.v = self.v_prev = self.v_nom

    @property
    def nu_prev(self) -> float:
        return self.v_prev / self.v_nom

    def step(self, summed_torque: float) -> None:
        target = min(max(self.v_nom - self.k_sag * summed_torque, self.v_min), self.v_nom)
        self.v_prev = self.v
        self.v = self.v + self.dt / self.t_rec * (target - self.v)


@dataclass
class DriveErrors:
    """Per-joint departures of the real drives (neutral: none). Arrays are (J,)."""

    scale: np.ndarray = field(default_factory=lambda: np.ones(len(vendor.JOINTS)))
    bias: np.ndarray = field(default_factory=lambda: np.zeros(len(vendor.JOINTS)))
    zero: np.ndarray = field(default_factory=lambda: np.zeros(len(vendor.JOINTS)))
    kp_scale: np.ndarray = field(default_factory=lambda: np.ones(len(vendor.JOINTS)))
    kd_scale: np.ndarray = field(default_factory=lambda: np.ones(len(vendor.JOINTS)))
    backlash: np.ndarray = field(default_factory=lambda: np.zeros(len(vendor.JOINTS)))
    latency_s: float = 0.0


class Drives:
    """All J drives; :meth:`torque` once per physics step with the true q, q̇."""

    def __init__(self, errors: DriveErrors, battery: Battery, q0: np.ndarray) -> None:
        self.err, self.battery = errors, battery
        self.kp = vendor.KP * errors.kp_scale
        self.kd = vendor.KD * errors.kd_scale
        self.slope = vendor.EFFORT / vendor.NO_LOAD_SPEED  # back-EMF N·m·s/rad
        self._play = q0 + errors.zero
        self._stamps: list[float] = []
        self._targets: list[np.ndarray] = []
        self._due = 0  # index of the target in force (time only moves forward)

    def command(self, t: float, target: np.ndarray) -> None:
        """A new target issued at time ``t`` (s)."""
        self._stamps.append(float(t))
        self._targets.append(np.asarray(target, dtype=float).copy())

    def _target_at(self, t: float) -> np.ndarray:
        # The drive acts on the latest target issued at or before t - latency
        # (before the first one arrives: the first one).
        due = t - self.err.latency_s + 1e-9
        while self._due + 1 < len(self._stamps) and self._stamps[self._due + 1] <= due:
            self._due += 1
        return self._targets[self._due]

    def torque(self, t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """(J,) N·m applied at physics time ``t``; steps the battery."""
        reading = q + self.err.zero
        b = self.err.backlash
        self._play = np.clip(self._play, reading - b, reading + b)
        seen = np.where(b > 0, self._play, reading)
        desired = self.kp * (self._target_at(t) - seen) - self.kd * qd
        nu = self.battery.nu_prev
        line = nu * vendor.EFFORT - self.slope * qd
        upper = np.clip(line, 0.0, vendor.EFFORT)
        lower = np.clip(line - 2 * nu * vendor.EFFORT, -vendor.EFFORT, 0.0)
        tau = np.clip(desired, lower, upper)
        tau = np.clip(self.err.scale * tau + self.err.bias, -vendor.EFFORT, vendor.EFFORT)
        self.battery.step(float(np.abs(tau).sum()))
        return tau
