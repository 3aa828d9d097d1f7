"""The safety supervisor: any fault puts the robot in damping mode in the same control tick.

Checked every tick (the first fault found is the reason, latched until an
operator ``start`` with every check passing):

============================  =====================================================
fault                         when
============================  =====================================================
``malformed_state``           a state whose vectors have the wrong shape
``nonfinite_observation``     NaN/Inf in the state or the policy input
``observation_out_of_range``  a policy input beyond ``max_abs_observation``
``nonfinite_action``          NaN/Inf in the policy output
``joint_limit``               a measured joint within ``joint_limit_margin`` of its stop
``stale_lidar``               the newest lidar frame older than ``lidar_timeout_s``
``missed_deadline``           ``max_consecutive_misses`` ticks in a row over ``deadline_s``
``low_battery``               battery voltage below ``min_battery_v``
``lost_communication``        no new state for ``comm_timeout_s``
``robot_damping``             the robot reports its own watchdog put it in damping
``operator_stop``             the operator said stop
============================  =====================================================

Damping = kp 0 and kd ``damping_kd`` on every joint: the robot sags instead of
fighting, the usual safe state of a torque-controlled humanoid.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from sparsetrav.hardware.pm01.deploy.messages import RobotMode, RobotState

log = logging.getLogger(__name__)

FAULTS = ("malformed_state", "nonfinite_observation", "observation_out_of_range",
          "nonfinite_action", "joint_limit", "stale_lidar", "missed_deadline", "low_battery",
          "lost_communication", "robot_damping", "operator_stop")


@dataclass(frozen=True)
class SupervisorConfig:
    """Thresholds of the safety checks (our defaults; the paper gives none)."""

    joint_limit_margin: float = -0.05
    """Trip when a measured joint comes this close to its hard stop [rad]; negative: this
    far past it. -0.05: hanging rests the shoulders at their stops, and MuJoCo's soft
    limits let a loaded joint read up to ~0.02 rad past (0.016 measured on the hanging
    PM-01), while on hardware a reading 0.05 rad past a stop is an encoder fault. Raise it
    for tasks that never load a stop."""
    lidar_timeout_s: float = 0.3
    """Trip when the newest lidar frame is older than this (3 missed frames at 10 Hz) [s]."""
    comm_timeout_s: float = 0.1
    """Trip when no new state arrived for this long (5 control ticks) [s]."""
    deadline_s: float = 0.010
    """A tick whose state-to-command time exceeds this missed its deadline [s]."""
    max_consecutive_misses: int = 3
    """Trip after this many missed deadlines in a row (one late tick is survivable)."""
    min_battery_v: float = 33.0
    """Trip below this battery voltage [V] (the model's floor is 30 V, nominal 51 V)."""
    max_abs_observation: float = 1e3
    """Trip when any policy input exceeds this magnitude (a broken sensor, not a state)."""
    damping_kd: float = 3.0
    """Joint damping in damping mode [N·m·s/rad] (kp is 0)."""

    def __post_init__(self) -> None:
        for name in ("lidar_timeout_s", "comm_timeout_s", "deadline_s", "max_abs_observation"):
            if not getattr(self, name) > 0:
                raise ValueError(f"supervisor.{name}={getattr(self, name)!r}: must be > 0")
        if self.max_consecutive_misses < 1:
            raise ValueError("supervisor.max_consecutive_misses must be >= 1, got "
                             f"{self.max_consecutive_misses}")
        if self.damping_kd < 0:
            raise ValueError(f"supervisor.damping_kd={self.damping_kd}: must be >= 0")


@dataclass(frozen=True)
class Trip:
    """Why the supervisor went to damping: ``fault`` (one of :data:`FAULTS`), a detail
    naming the value, the tick and the deploy clock time [s]."""

    fault: str
    detail: str
    tick: int
    time_s: float

    def __str__(self) -> str:
        return f"{self.fault}: {self.detail} (tick {self.tick}, t={self.time_s:.3f} s)"


class Supervisor:
    """Holds the run/damping state and the latched reason (see the module docstring)."""

    def __init__(self, config: SupervisorConfig, joint_names: tuple[str, ...],
                 pos_lower: np.ndarray, pos_upper: np.ndarray) -> None:
        self.config = config
        self.joint_names = joint_names
        self.lower = np.asarray(pos_lower, float) + config.joint_limit_margin
        self.upper = np.asarray(pos_upper, float) - config.joint_limit_margin
        self.running = False
        self.reason: Trip | None = None
        self.trips: list[Trip] = []
        self.consecutive_misses = 0
        self.missed_total = 0
        self.tick = 0
        self.time_s = 0.0

    # -- state machine ------------------------------------------------------------
    def trip(self, fault: str, detail: str) -> Trip:
        """Go to damping now (if running) and log why; returns the trip."""
        trip = Trip(fault, detail, self.tick, self.time_s)
        if self.running:
            self.running = False
            self.reason = trip
            self.trips.append(trip)
            log.warning("damping: %s", trip)
        return trip

    def start(self, fault: str | None) -> bool:
        """Operator start: run if no check fails now (``fault`` = the current check's result)."""
        if fault is not None:
            log.warning("start refused: %s", fault)
            return False
        self.running, self.reason, self.consecutive_misses = True, None, 0
        return True

    # -- checks (each returns ``(fault, detail)`` or None) -------------------------------
    def check_state(self, state: RobotState | None, num_joints: int, comm_age_s: float,
                    lidar_age_s: float | None, first_pd_seq: int | None = None
                    ) -> tuple[str, str] | None:
        """State checks; ``first_pd_seq``: seq of this run's first PD command (None: not
        running), so a robot that applied it and still reports damping has faulted."""
        cfg = self.config
        if state is None or comm_age_s > cfg.comm_timeout_s:
            return "lost_communication", (f"no state for {comm_age_s:.3f} s > "
                                          f"{cfg.comm_timeout_s} s")
        for name in ("q", "qd", "tau"):
            shape = np.shape(getattr(state, name))
            if shape != (num_joints,):
                return "malformed_state", f"state.{name} has shape {shape}, want ({num_joints},)"
        for name, n in (("imu_quat", 4), ("imu_gyro", 3), ("base_pos", 3), ("base_quat", 4)):
            if np.shape(getattr(state, name)) != (n,):
                return "malformed_state", f"state.{name} has shape {np.shape(getattr(state, name))}"
        for name in ("q", "qd", "imu_quat", "imu_gyro", "base_pos", "base_quat"):
            bad = ~np.isfinite(np.asarray(getattr(state, name), dtype=np.float64))
            if bad.any():
                return "nonfinite_observation", f"state.{name}[{int(np.flatnonzero(bad)[0])}]"
        q = np.asarray(state.q, dtype=np.float64)
        out = (q < self.lower) | (q > self.upper)
        if out.any():
            i = int(np.flatnonzero(out)[0])
            return "joint_limit", (f"{self.joint_names[i]} at {q[i]:.4f} rad, beyond "
                                   f"margin {cfg.joint_limit_margin} rad of its stops "
                                   f"[{self.lower[i] - cfg.joint_limit_margin:.4f}, "
                                   f"{self.upper[i] + cfg.joint_limit_margin:.4f}]")
        if not np.isfinite(state.voltage) or state.voltage < cfg.min_battery_v:
            return "low_battery", f"{state.voltage:.2f} V < {cfg.min_battery_v} V"
        if lidar_age_s is not None and lidar_age_s > cfg.lidar_timeout_s:
            return "stale_lidar", f"newest frame {lidar_age_s:.3f} s old > {cfg.lidar_timeout_s} s"
        if (first_pd_seq is not None and state.mode == RobotMode.DAMPING
                and state.command_seq >= first_pd_seq):
            return "robot_damping", (f"the robot reports damping after applying command "
                                     f"{state.command_seq} (its watchdog fired or it refused)")
        return None

    def check_vector(self, what: str, x: np.ndarray, limit: float | None = None
                     ) -> tuple[str, str] | None:
        """NaN/Inf (and, with ``limit``, magnitude) check of a policy input or output."""
        finite = np.isfinite(x)
        if not finite.all():
            kind = "nonfinite_observation" if what != "action" else "nonfinite_action"
            return kind, f"{what}[{int(np.flatnonzero(~finite.reshape(-1))[0])}] is not finite"
        if limit is not None:
            big = np.abs(x) > limit
            if big.any():
                i = int(np.flatnonzero(big.reshape(-1))[0])
                return "observation_out_of_range", (f"{what}[{i}]={x.reshape(-1)[i]:.3g} beyond "
                                                    f"±{limit}")
        return None

    def check_deadline(self, loop_s: float) -> tuple[str, str] | None:
        """Count a tick's state-to-command time; a fault after too many misses in a row."""
        cfg = self.config
        if loop_s > cfg.deadline_s:
            self.missed_total += 1
            self.consecutive_misses += 1
        else:
            self.consecutive_misses = 0
        if self.consecutive_misses >= cfg.max_consecutive_misses:
            return "missed_deadline", (f"{self.consecutive_misses} ticks in a row over "
                                       f"{cfg.deadline_s * 1e3:.1f} ms (last "
                                       f"{loop_s * 1e3:.2f} ms)")
        return None
