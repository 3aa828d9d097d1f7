"""The ``udp`` transport: the deploy side of the wire protocol (:mod:`.protocol`).

``connect`` sends HELLO every ``hello_interval_s`` until the robot answers
INFO (or ``connect_timeout`` passes); ``poll`` drains the socket without
blocking and keeps the newest state and the newest complete lidar frame;
``send`` is one datagram. Sequence gaps (lost datagrams) and stale repeats
are counted in :meth:`UdpTransport.stats`; losing the link entirely is the
supervisor's ``lost_communication`` (no new state for ``comm_timeout_s``).
"""

from __future__ import annotations

import contextlib
import logging
import socket
import time
from dataclasses import dataclass

from sparsetrav.hardware.pm01.deploy import protocol as p
from sparsetrav.hardware.pm01.deploy.messages import (
    JointCommand,
    LidarScan,
    RobotInfo,
    RobotState,
)

log = logging.getLogger(__name__)
DEFAULT_PORT = 47_110


@dataclass(frozen=True)
class UdpConfig:
    host: str = "127.0.0.1"  # the robot's (bridge's) address
    port: int = DEFAULT_PORT  # the robot's UDP port
    bind_host: str = "0.0.0.0"  # local address to receive on
    bind_port: int = 0  # local port (0: any free port)
    hello_interval_s: float = 0.2  # HELLO resend interval while connecting [s]
    recv_buffer_bytes: int = 4 * 1024 * 1024  # room for a few native lidar frames


class UdpTransport:
    name = "udp"

    def __init__(self, config: UdpConfig | None = None) -> None:
        self.config = cfg = config or UdpConfig()
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, cfg.recv_buffer_bytes)
        self.sock.bind((cfg.bind_host, cfg.bind_port))
        self.sock.setblocking(False)
        self.robot = (cfg.host, cfg.port)
        self.seqs = p.SeqTracker()
        self.lidar = p.LidarAssembler()
        self.hello_seq = 0
        self.sent = 0
        self.malformed = 0

    def connect(self, timeout_s: float = 10.0) -> RobotInfo:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.hello_seq += 1
            hello = {"client": "sparsetrav-deploy", "protocol": p.PROTOCOL_VERSION}
            self.sock.sendto(p.pack_json(p.MsgType.HELLO, self.hello_seq, time.monotonic_ns(),
                                         hello), self.robot)
            until = time.monotonic() + self.config.hello_interval_s
            while time.monotonic() < until:
                for header, payload in self._receive(wait_s=until - time.monotonic()):
                    if header.type == p.MsgType.INFO:
                        info = p.parse_info(p.unpack_json(payload))
                        log.info("connected to %s at %s:%d", info.robot, *self.robot)
                        return info
        raise TimeoutError(f"no INFO from {self.robot[0]}:{self.robot[1]} within {timeout_s} s; "
                           "is the robot bridge (or `sparsetrav deploy sim-robot`) running?")

    def _receive(self, wait_s: float = 0.0):
        """Yield ``(header, payload)`` of every valid datagram waiting (after ``wait_s``)."""
        if wait_s > 0:
            self.sock.settimeout(wait_s)
            try:
                first = [self.sock.recvfrom(65_536)]
            except (TimeoutError, BlockingIOError):
                first = []
            finally:
                self.sock.setblocking(False)
        else:
            first = []
        for data, addr in first:
            yield from self._parse(data, addr)
        while True:
            try:
                data, addr = self.sock.recvfrom(65_536)
            except (BlockingIOError, InterruptedError):
                return
            yield from self._parse(data, addr)

    def _parse(self, data: bytes, addr):
        try:
            yield p.unpack(data)
        except p.ProtocolError as exc:
            self.malformed += 1
            log.debug("dropped datagram from %s: %s", addr, exc)

    def poll(self) -> tuple[RobotState | None, LidarScan | None]:
        newest = scan = None
        for header, payload in self._receive():
            try:
                if header.type == p.MsgType.STATE and self.seqs.accept(header):
                    newest = (header, payload)  # decode only the newest (200 Hz vs 50 Hz)
                elif header.type == p.MsgType.LIDAR and self.seqs.accept(header):
                    scan = self.lidar.add(header, payload) or scan
            except p.ProtocolError as exc:
                self.malformed += 1
                log.debug("dropped %s: %s", header.type.name, exc)
        state = None
        if newest is not None:
            try:
                state = p.unpack_state(*newest)
            except p.ProtocolError as exc:
                self.malformed += 1
                log.debug("dropped STATE: %s", exc)
        return state, scan

    def send(self, command: JointCommand | None) -> None:
        if command is None:
            return
        self.sock.sendto(p.pack_command(command), self.robot)
        self.sent += 1

    def close(self) -> None:
        with contextlib.suppress(OSError):  # the robot may be gone already
            self.sock.sendto(p.pack(p.MsgType.BYE, 1, time.monotonic_ns()), self.robot)
        self.sock.close()

    def stats(self) -> dict[str, int]:
        return {"commands_sent": self.sent, "messages_received": self.seqs.received,
                "messages_lost": self.seqs.lost, "messages_stale": self.seqs.stale,
                "malformed": self.malformed, "lidar_frames": self.lidar.frames_complete,
                "lidar_frames_dropped": self.lidar.frames_dropped}
