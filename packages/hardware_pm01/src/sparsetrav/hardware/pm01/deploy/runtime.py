"""The 50 Hz deploy loop: state → observation → student → supervisor → joint command.

One tick (:meth:`DeployRuntime.tick`):

1. operator commands due now (start, stop, goal, trigger);
2. ``transport.poll()``: newest state; newest complete lidar frame → the
   policy grid, held until the next frame (10 Hz, asynchronous to the loop);
3. supervisor checks on the state (communication, shapes, NaN, joint-limit
   margin, battery, lidar age, the robot's own damping);
4. running: observation (the env's code, see :mod:`.observation`), one
   explicit-state student step, NaN check of the action, targets =
   ``action_offset + action_scale · clip(action, ±action_clip)`` (per action joint) clipped to
   the soft joint band, sent with the metadata's kp/kd;
5. deadline: the state-to-command time (tick start to command ready) is
   checked against ``deadline_s``; too many misses in a row → damping;
6. any fault → the command of *this* tick is the damping command; send;
   hand the tick to the recorder.

Before the first start nothing is sent (the robot stays in its own hold mode).
After a fault the loop keeps sending damping commands until an operator start.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np

from sparsetrav.core.policy import ExportedPolicy
from sparsetrav.hardware.pm01.deploy.clock import RealClock, VirtualClock
from sparsetrav.hardware.pm01.deploy.lidar_grid import GridSpec, policy_grid
from sparsetrav.hardware.pm01.deploy.messages import (
    CommandMode,
    JointCommand,
    LidarScan,
    RobotInfo,
    RobotState,
)
from sparsetrav.hardware.pm01.deploy.observation import ObservationBuilder
from sparsetrav.hardware.pm01.deploy.operator import OperatorCommand, OperatorQueue
from sparsetrav.hardware.pm01.deploy.robot_config import (
    DeployRobot,
    check_policy_fits_robot,
    check_robot_info,
)
from sparsetrav.hardware.pm01.deploy.supervisor import Supervisor, SupervisorConfig, Trip

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class RuntimeConfig:
    supervisor: SupervisorConfig = field(default_factory=SupervisorConfig)
    realtime: bool = True  # pace ticks by the wall clock (False: lock-step, sim only)
    autostart: bool = False  # start at the first tick (no operator needed)
    goal_xy: tuple[float, float] = (0.0, 0.0)  # initial goal, odometry frame [m]
    start_window_s: float = 1.0  # a start waits this long for failing checks to clear [s]
    connect_timeout_s: float = 10.0


@dataclass
class TickRecord:
    """What one tick saw and did (the recorder's input).

    ``loop_s``: state-to-command time [s]; ``command`` None before the first start.
    """

    tick: int
    time_s: float
    loop_s: float
    state: RobotState | None
    scan: LidarScan | None
    command: JointCommand | None
    running: bool
    trip: Trip | None = None


WARM_UP_CALLS = 3  # TorchScript's profiling executor optimizes after its second call


class DeployRuntime:
    """Runs an exported student on a robot through a transport (see the module docstring)."""

    def __init__(self, policy: ExportedPolicy, robot: DeployRobot, transport,
                 config: RuntimeConfig | None = None, operator: OperatorQueue | None = None,
                 recorder=None, clock=None) -> None:
        self.config = cfg = config or RuntimeConfig()
        self.meta = meta = policy.metadata
        check_policy_fits_robot(meta, robot)
        self.policy, self.robot, self.transport, self.recorder = policy, robot, transport, recorder
        self.operator = operator or OperatorQueue()
        self.period = 1.0 / meta.control_rate_hz
        self.clock = clock or (RealClock(self.period) if cfg.realtime
                               else VirtualClock(self.period))
        self.supervisor = Supervisor(cfg.supervisor, robot.joint_names, robot.pos_lower,
                                     robot.pos_upper)
        self.builder = ObservationBuilder(meta)
        self.builder.set_goal(cfg.goal_xy)
        names = list(meta.joint_names)
        self.action_ids = np.array([names.index(n) for n in meta.action_joints])
        self.offset = np.asarray(meta.action_offset, dtype=np.float64)
        self.action_scale = np.asarray(meta.action_scale, dtype=np.float64)  # (A,)
        self.kp = np.asarray(meta.kp, dtype=np.float64)
        self.kd = np.asarray(meta.kd, dtype=np.float64)
        self.damping_kd = np.full(robot.num_joints, cfg.supervisor.damping_kd)
        self.grid = GridSpec.from_metadata(meta.lidar) if meta.observation.get(
            "lidar_group") else None
        a, e = self.grid.grid_shape if self.grid else (0, 0)
        self.lidar_obs = np.full((1, a, e, 4), self.grid.invalid_value if self.grid else 0.0,
                                 dtype=np.float32)
        self.lidar_stamp_ns: int | None = None
        self.state: RobotState | None = None
        self.last_state_time = -np.inf
        self.good_q = robot.default_pos.copy()  # last finite measured pose (damping targets)
        self.info: RobotInfo | None = None
        self.ticks = 0
        self.seq = 0
        self.started_once = False
        self.run_first_seq = 0
        self._start_until: float | None = None
        self.loop_times: list[float] = []  # state-to-command time of every tick [s]
        self.policy_ticks: list[bool] = []  # whether that tick ran the student

    # -- session ------------------------------------------------------------------------
    def connect(self) -> RobotInfo:
        """Handshake; refuses a robot whose joint order is not the robot config's."""
        self.info = self.transport.connect(self.config.connect_timeout_s)
        check_robot_info(self.info, self.robot)
        self.warm_up()
        if self.recorder is not None:
            self.recorder.begin(self.info, self.robot, self.meta)
        return self.info

    def warm_up(self, calls: int = WARM_UP_CALLS) -> None:
        """Run the student on a zero observation and throw the result away.

        The first calls of a TorchScript graph (its profiling executor) or an ONNX
        session are several times slower than the rest (~15 ms against 0.3 ms here):
        on the first ticks of a run they would miss the deadline three times in a row
        and trip the supervisor before the robot moved. The GRU state is untouched.
        """
        obs = np.zeros((1, self.builder.width), dtype=np.float32)
        for _ in range(calls):
            self.policy.step_state(obs, self.lidar_obs, np.zeros_like(self.policy.h))

    def run(self, duration_s: float | None = None) -> dict:
        """Tick until ``duration_s`` [s] (None: until Ctrl-C); returns :meth:`summary`."""
        if self.info is None:
            self.connect()
        if self.config.autostart:
            self.operator.put(OperatorCommand("start"))
        ticks = None if duration_s is None else round(duration_s / self.period)
        self.clock.start()  # time zero (and ``--at`` schedules) at the first tick
        try:
            while ticks is None or self.ticks < ticks:
                self.tick()
                self.clock.wait()
        except KeyboardInterrupt:
            log.warning("interrupted: damping")
            self.supervisor.trip("operator_stop", "interrupted (Ctrl-C)")
        finally:
            if self.started_once:  # leave the robot damped, not on its last target
                self.transport.send(self._damping())
            self.transport.close()
            if self.recorder is not None:
                self.recorder.close()
        return self.summary()

    # -- one tick -------------------------------------------------------------------------
    def tick(self) -> TickRecord:
        t0 = time.perf_counter()
        sup = self.supervisor
        now = self.clock.now()
        sup.tick, sup.time_s = self.ticks, now
        trips_before = len(sup.trips)
        for command in self.operator.drain(now):
            self._operator(command, now)
        state, scan = self.transport.poll()
        if state is not None and (self.state is None or state.seq != self.state.seq):
            self.state, self.last_state_time = state, now
        if scan is not None:
            self._take_scan(scan)
        state = self.state
        fault = sup.check_state(state, self.robot.num_joints, now - self.last_state_time,
                                self._lidar_age(state),
                                self.run_first_seq if sup.running else None)
        self._remember_pose(state)
        if self._start_until is not None:
            self._try_start(fault, state, now)
        if fault is not None:
            sup.trip(*fault)
        command = self._policy_command(state) if sup.running else None
        loop_s = time.perf_counter() - t0
        self.loop_times.append(loop_s)
        self.policy_ticks.append(command is not None)
        late = sup.check_deadline(loop_s)
        if late is not None and sup.running:
            sup.trip(*late)
            command = None
        if command is None and self.started_once:
            command = self._damping()
        self.transport.send(command)
        trip = sup.trips[-1] if len(sup.trips) > trips_before else None
        record = TickRecord(self.ticks, now, loop_s, state, scan, command, sup.running, trip)
        if self.recorder is not None:
            self.recorder.record(record)
        self.ticks += 1
        return record

    def _remember_pose(self, state: RobotState | None) -> None:
        if state is None:
            return
        q = np.asarray(state.q)
        if q.shape == self.good_q.shape and q.dtype.kind == "f" and np.isfinite(q).all():
            self.good_q = q.astype(np.float64)

    def _operator(self, command: OperatorCommand, now: float) -> None:
        log.info("operator: %s", command.kind)
        if command.kind == "stop":
            self._start_until = None
            self.supervisor.trip("operator_stop", "operator stop")
        elif command.kind == "start":
            self._start_until = now + self.config.start_window_s
        elif command.kind == "goal":
            self.builder.set_goal(command.goal_xy)
        elif command.kind == "trigger":
            self.builder.trigger[0] = True

    def _try_start(self, fault, state: RobotState | None, now: float) -> None:
        if fault is None and state is not None:
            if self.supervisor.start(None):
                self.builder.restart(state)
                self.builder.trigger[0] = False
                self.policy.reset(1)
                self.started_once = True
                self.run_first_seq = self.seq + 1  # this tick's PD command
                self._start_until = None
                log.info("started at tick %d", self.ticks)
        elif now >= self._start_until:
            log.warning("start refused: %s: %s", *(fault or ("no_state", "no state yet")))
            self._start_until = None

    def _take_scan(self, scan: LidarScan) -> None:
        if self.grid is None:
            return
        try:
            policy_grid(np.asarray(scan.points), self.robot.lidar, self.grid,
                        out=self.lidar_obs[0])
        except (ValueError, TypeError) as exc:  # a malformed frame: keep the old one (it ages)
            log.warning("lidar frame %s dropped: %s", scan.frame_id, exc)
            return
        self.lidar_stamp_ns = int(scan.stamp_ns)

    def _lidar_age(self, state: RobotState | None) -> float | None:
        if self.grid is None:
            return None
        if self.lidar_stamp_ns is None or state is None:
            return np.inf
        try:
            return (int(state.stamp_ns) - self.lidar_stamp_ns) * 1e-9
        except (TypeError, ValueError, OverflowError):
            return np.inf

    def _policy_command(self, state: RobotState) -> JointCommand | None:
        sup, meta = self.supervisor, self.meta
        try:
            obs = self.builder.observe(state)
        except (ValueError, TypeError, RuntimeError, IndexError) as exc:
            sup.trip("malformed_state", f"observation failed: {exc}")
            return None
        fault = sup.check_vector("observation", obs, sup.config.max_abs_observation)
        if fault is not None:
            sup.trip(*fault)
            return None
        actions, h = self.policy.step_state(obs, self.lidar_obs, self.policy.h)
        fault = sup.check_vector("action", actions)
        if fault is not None or np.shape(actions) != (1, meta.num_actions):
            sup.trip(*(fault or ("nonfinite_action", f"action shape {np.shape(actions)}")))
            return None
        self.policy.h = h
        action = np.clip(np.asarray(actions[0], dtype=np.float64), -meta.action_clip,
                         meta.action_clip)
        self.builder.set_last_action(action)
        target = self.offset.copy()  # held joints stay at their offset (the env's targets)
        target[self.action_ids] += self.action_scale * action
        return self._command(CommandMode.PD, target, self.kp, self.kd, state.seq)

    def _damping(self) -> JointCommand:
        state_seq = self.state.seq if self.state is not None else 0
        return self._command(CommandMode.DAMPING, self.good_q, np.zeros_like(self.kp),
                             self.damping_kd, state_seq)

    def _command(self, mode: CommandMode, target: np.ndarray, kp: np.ndarray, kd: np.ndarray,
                 state_seq: int) -> JointCommand:
        self.seq += 1
        # Always inside the soft band (the sim's target filter), so no command is ever
        # out of limits, whatever the policy or the sensors produced.
        target = np.clip(target, self.robot.soft_lower, self.robot.soft_upper)
        return JointCommand(self.seq, time.monotonic_ns(), mode, target, kp.copy(), kd.copy(),
                            int(state_seq))

    # -- report ---------------------------------------------------------------------------
    def summary(self) -> dict:
        """Counts and state-to-command times [ms] of all ticks (``loop_ms``) and of the
        ticks that ran the student (``policy_loop_ms``; damping ticks are much cheaper)."""
        times = np.asarray(self.loop_times) * 1e3
        sup = self.supervisor
        return {
            "ticks": self.ticks, "duration_s": self.ticks * self.period,
            "policy_ticks": int(np.sum(self.policy_ticks)),
            "loop_ms": _stats(times),
            "policy_loop_ms": _stats(times[np.asarray(self.policy_ticks, dtype=bool)]),
            "deadline_ms": sup.config.deadline_s * 1e3, "missed_deadlines": sup.missed_total,
            "clock_overruns": self.clock.overruns, "running": sup.running,
            "trips": [str(t) for t in sup.trips], "transport_stats": self.transport.stats(),
        }


def _stats(ms: np.ndarray) -> dict[str, float]:
    if not len(ms):
        return {"p50": 0.0, "p99": 0.0, "max": 0.0}
    return {"p50": float(np.percentile(ms, 50)), "p99": float(np.percentile(ms, 99)),
            "max": float(ms.max())}
