"""``sparsetrav deploy sim-robot``: the MuJoCo PM-01 served at real time over the UDP protocol.

It plays the robot side of docs/deploy_protocol.md, so the deploy stack runs
against it as against a bridge node on the real robot:

* answers HELLO with INFO (joint order, lidar grid, rates, the scene MJCF if it fits);
* steps physics at real time (one 5 ms step per wall-clock 5 ms; a step that
  falls more than ``max_lag_s`` behind resynchronises and is counted);
* sends STATE every ``state_every`` physics steps (200 Hz by default) and each
  10 Hz lidar frame as LIDAR chunks, to the last client that said HELLO;
* applies each newer COMMAND from the next physics step on;
* watchdog: after the first command, no newer command for
  ``command_timeout_s`` → damping (RobotMode.DAMPING in every state); BYE → damping.
"""

from __future__ import annotations

import dataclasses
import logging
import socket
import time
from dataclasses import dataclass, field

from sparsetrav.hardware.pm01.deploy import protocol as p
from sparsetrav.hardware.pm01.deploy.messages import RobotMode
from sparsetrav.hardware.pm01.deploy.sim_robot import SimRobot, SimRobotConfig
from sparsetrav.hardware.pm01.deploy.udp import DEFAULT_PORT

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SimServerConfig:
    robot: SimRobotConfig = field(default_factory=SimRobotConfig)
    host: str = "127.0.0.1"  # address to serve on
    port: int = DEFAULT_PORT
    state_every: int = 1  # physics steps per STATE message (1: 200 Hz)
    command_timeout_s: float = 0.1  # watchdog: damping after this long without a command [s]
    max_lag_s: float = 0.05  # behind real time by more than this: resynchronise [s]


class SimRobotServer:
    """Serves one :class:`SimRobot`; :meth:`serve` runs until ``duration_s`` or BYE/Ctrl-C."""

    def __init__(self, config: SimServerConfig | None = None, robot: SimRobot | None = None
                 ) -> None:
        self.config = cfg = config or SimServerConfig()
        self.robot = robot or SimRobot(cfg.robot)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 4 * 1024 * 1024)
        self.sock.bind((cfg.host, cfg.port))
        self.sock.setblocking(False)
        self.address = self.sock.getsockname()
        self.client = None
        self.seqs = p.SeqTracker()
        self.lidar_seq = 0
        self.info_seq = 0
        self.last_command_at: float | None = None
        self.steps = 0
        self.resyncs = 0
        self.commands = 0
        self.finished = False

    def _handle(self, now: float) -> None:
        while True:
            try:
                data, addr = self.sock.recvfrom(65_536)
            except (BlockingIOError, InterruptedError):
                return
            try:
                header, payload = p.unpack(data)
                if header.type == p.MsgType.HELLO:
                    if addr != self.client and self.client is not None:
                        self.robot.reset()  # a new session starts from the keyframe
                    self.client, self.seqs = addr, p.SeqTracker()
                    self.last_command_at = None
                    self.info_seq += 1
                    info = dataclasses.replace(
                        self.robot.info(1.0 / (self.robot.dt * self.config.state_every)),
                        command_timeout_s=self.config.command_timeout_s)
                    self.sock.sendto(p.pack_json(p.MsgType.INFO, self.info_seq,
                                                 self._stamp(), p.info_body(info)), addr)
                    log.info("client %s:%d connected", *addr)
                elif header.type == p.MsgType.COMMAND and addr == self.client:
                    if self.seqs.accept(header):
                        self.robot.apply(p.unpack_command(header, payload))
                        self.last_command_at = now
                        self.commands += 1
                elif header.type == p.MsgType.BYE and addr == self.client:
                    log.info("client said BYE: damping")
                    self.robot.damp()
                    self.finished = True
            except p.ProtocolError as exc:
                log.warning("dropped datagram from %s: %s", addr, exc)

    def _stamp(self) -> int:
        return round(self.robot.time_s * 1e9)

    def _publish(self) -> None:
        if self.client is None:
            return
        if self.steps % self.config.state_every == 0:
            self.sock.sendto(p.pack_state(self.robot.state()), self.client)
        scan = self.robot.take_scan()
        if scan is not None:
            for datagram in p.pack_lidar(scan, self.lidar_seq + 1):
                self.sock.sendto(datagram, self.client)
                self.lidar_seq += 1

    def serve(self, duration_s: float | None = None, until_bye: bool = True) -> dict:
        """Run at real time; stop after ``duration_s`` of physics, or on BYE if ``until_bye``."""
        dt, cfg = self.robot.dt, self.config
        start = next_step = time.monotonic()
        try:
            while duration_s is None or self.steps * dt < duration_s:
                now = time.monotonic()
                self._handle(now)
                if until_bye and self.finished:
                    break
                timed_out = (self.last_command_at is not None
                             and now - self.last_command_at > cfg.command_timeout_s)
                if timed_out and self.robot.mode != RobotMode.DAMPING:
                    log.warning("no command for %.3f s: damping", now - self.last_command_at)
                    self.robot.damp()
                self.robot.step()
                self.steps += 1
                self._publish()
                next_step += dt
                delay = next_step - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                elif -delay > cfg.max_lag_s:
                    self.resyncs += 1
                    next_step = time.monotonic()
        except KeyboardInterrupt:
            log.info("interrupted")
        finally:
            self.sock.close()
        wall = time.monotonic() - start
        return {"sim_s": self.steps * dt, "wall_s": wall, "steps": self.steps,
                "resyncs": self.resyncs, "commands": self.commands,
                "commands_lost": self.seqs.lost, "mode": self.robot.mode.name}
