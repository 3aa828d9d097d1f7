"""The deploy wire protocol, version 1: little-endian binary datagrams (docs/deploy_protocol.md).

Every datagram = a 24-byte header + payload::

    magic "SPTV" | version u16 | type u8 | flags u8 | seq u32 | stamp_ns u64 | length u32

``seq`` counts per sender and message type (a receiver drops a seq at or
below the newest it saw and counts gaps as lost); ``stamp_ns`` is the
sender's monotonic clock. Payloads (J = joints, f8 = float64, f4 = float32):

* HELLO (deploy → robot) / INFO (robot → deploy): UTF-8 JSON objects;
* STATE: ``J u16, mode u8, 0 u8, command_seq u32`` then f8 ``q[J] qd[J]
  tau[J] imu_quat[4] imu_gyro[3] imu_acc[3] base_pos[3] base_quat[4] voltage
  current``;
* COMMAND: ``J u16, mode u8, 0 u8, state_seq u32`` then f8 ``q_target[J] kp[J] kd[J]``;
* LIDAR (one chunk of a frame): ``frame_id u32, H u16, W u16, row0 u16,
  rows u16, chunk u16, chunks u16`` then f8 ``sensor_pos[3] sensor_quat[4]``
  then f4 ``points[rows, W, 3]`` (rows ``row0 .. row0 + rows`` of the H × W frame);
* BYE: empty (either side ends the session; the robot then damps).
"""

from __future__ import annotations

import enum
import json
import struct
from dataclasses import dataclass

import numpy as np

from sparsetrav.hardware.pm01.deploy.messages import (
    CommandMode,
    JointCommand,
    LidarScan,
    RobotInfo,
    RobotMode,
    RobotState,
)

PROTOCOL_VERSION = 1
MAGIC = b"SPTV"
HEADER = struct.Struct("<4sHBBIQI")
STATE_HEAD = struct.Struct("<HBBI")
COMMAND_HEAD = struct.Struct("<HBBI")
LIDAR_HEAD = struct.Struct("<IHHHHHH")
MAX_PAYLOAD = 60_000  # under the 65,507-byte UDP limit, with room for the header
RESTART_GAP = 1000  # a seq this far below the newest means the sender restarted


class MsgType(enum.IntEnum):
    HELLO = 1
    INFO = 2
    STATE = 3
    COMMAND = 4
    LIDAR = 5
    BYE = 6


class ProtocolError(ValueError):
    """A datagram that is not a valid message of this protocol version."""


@dataclass(frozen=True)
class Header:
    type: MsgType
    seq: int
    stamp_ns: int


def pack(msg_type: MsgType, seq: int, stamp_ns: int, payload: bytes = b"") -> bytes:
    return HEADER.pack(MAGIC, PROTOCOL_VERSION, int(msg_type), 0, seq & 0xFFFFFFFF,
                       int(stamp_ns) & 0xFFFFFFFFFFFFFFFF, len(payload)) + payload


def unpack(data: bytes) -> tuple[Header, memoryview]:
    if len(data) < HEADER.size:
        raise ProtocolError(f"datagram of {len(data)} bytes is shorter than the header")
    magic, version, kind, _flags, seq, stamp, length = HEADER.unpack_from(data)
    if magic != MAGIC:
        raise ProtocolError(f"bad magic {magic!r}: not a sparsetrav deploy datagram")
    if version != PROTOCOL_VERSION:
        raise ProtocolError(f"protocol version {version}, this side speaks "
                            f"{PROTOCOL_VERSION}; update the bridge or sparsetrav")
    if len(data) != HEADER.size + length:
        raise ProtocolError(f"header says {length} payload bytes, got "
                            f"{len(data) - HEADER.size}")
    try:
        msg_type = MsgType(kind)
    except ValueError:
        raise ProtocolError(f"unknown message type {kind}") from None
    return Header(msg_type, seq, stamp), memoryview(data)[HEADER.size:]


# -- JSON messages -------------------------------------------------------------------------
def pack_json(msg_type: MsgType, seq: int, stamp_ns: int, body: dict) -> bytes:
    payload = json.dumps(body, separators=(",", ":")).encode()
    if len(payload) > MAX_PAYLOAD:
        raise ProtocolError(f"{msg_type.name} JSON of {len(payload)} bytes exceeds "
                            f"{MAX_PAYLOAD}; leave large fields (scene_mjcf) out")
    return pack(msg_type, seq, stamp_ns, payload)


def unpack_json(payload: memoryview) -> dict:
    try:
        body = json.loads(bytes(payload).decode())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ProtocolError(f"JSON payload does not parse: {exc}") from None
    if not isinstance(body, dict):
        raise ProtocolError("JSON payload must be an object")
    return body


def info_body(info: RobotInfo) -> dict:
    """INFO's JSON; the scene MJCF travels only if it fits one datagram."""
    body = {"robot": info.robot, "joint_names": list(info.joint_names),
            "lidar_grid": info.lidar_grid, "state_rate_hz": info.state_rate_hz,
            "command_timeout_s": info.command_timeout_s, "protocol": PROTOCOL_VERSION}
    if len(info.scene_mjcf.encode()) + 2048 < MAX_PAYLOAD:
        body["scene_mjcf"] = info.scene_mjcf
    return body


def parse_info(body: dict) -> RobotInfo:
    try:
        return RobotInfo(robot=str(body["robot"]),
                         joint_names=tuple(str(n) for n in body["joint_names"]),
                         lidar_grid=str(body.get("lidar_grid", "decimated")),
                         state_rate_hz=float(body.get("state_rate_hz", 0.0)),
                         command_timeout_s=float(body.get("command_timeout_s", 0.0)),
                         scene_mjcf=str(body.get("scene_mjcf", "")))
    except (KeyError, TypeError, ValueError) as exc:
        raise ProtocolError(f"INFO lacks or mistypes a field ({exc}); it needs robot and "
                            "joint_names") from None


# -- STATE / COMMAND -----------------------------------------------------------------------
def pack_state(state: RobotState) -> bytes:
    j = state.num_joints
    vec = np.concatenate([state.q, state.qd, state.tau, state.imu_quat, state.imu_gyro,
                          state.imu_acc, state.base_pos, state.base_quat,
                          [state.voltage, state.current]]).astype("<f8")
    head = STATE_HEAD.pack(j, int(state.mode), 0, state.command_seq & 0xFFFFFFFF)
    return pack(MsgType.STATE, state.seq, state.stamp_ns, head + vec.tobytes())


def unpack_state(header: Header, payload: memoryview) -> RobotState:
    if len(payload) < STATE_HEAD.size:
        raise ProtocolError("STATE payload shorter than its fixed part")
    j, mode, _, command_seq = STATE_HEAD.unpack_from(payload)
    n = 3 * j + 19
    if len(payload) != STATE_HEAD.size + 8 * n:
        raise ProtocolError(f"STATE for {j} joints must carry {n} float64, got "
                            f"{(len(payload) - STATE_HEAD.size) / 8:g}")
    v = np.frombuffer(payload, dtype="<f8", offset=STATE_HEAD.size).astype(np.float64)
    cut = np.cumsum([j, j, j, 4, 3, 3, 3, 4, 1])
    q, qd, tau, quat, gyro, acc, pos, bquat, volt, cur = np.split(v, cut)
    try:
        robot_mode = RobotMode(mode)
    except ValueError:
        raise ProtocolError(f"STATE mode {mode} is not a RobotMode") from None
    return RobotState(header.seq, header.stamp_ns, q, qd, tau, quat, gyro, acc, pos, bquat,
                      float(volt[0]), float(cur[0]), robot_mode, command_seq)


def pack_command(command: JointCommand) -> bytes:
    j = len(command.q_target)
    vec = np.concatenate([command.q_target, command.kp, command.kd]).astype("<f8")
    head = COMMAND_HEAD.pack(j, int(command.mode), 0, command.state_seq & 0xFFFFFFFF)
    return pack(MsgType.COMMAND, command.seq, command.stamp_ns, head + vec.tobytes())


def unpack_command(header: Header, payload: memoryview) -> JointCommand:
    if len(payload) < COMMAND_HEAD.size:
        raise ProtocolError("COMMAND payload shorter than its fixed part")
    j, mode, _, state_seq = COMMAND_HEAD.unpack_from(payload)
    if len(payload) != COMMAND_HEAD.size + 24 * j:
        raise ProtocolError(f"COMMAND for {j} joints must carry {3 * j} float64")
    v = np.frombuffer(payload, dtype="<f8", offset=COMMAND_HEAD.size).astype(np.float64)
    try:
        cmd_mode = CommandMode(mode)
    except ValueError:
        raise ProtocolError(f"COMMAND mode {mode} is not a CommandMode") from None
    return JointCommand(header.seq, header.stamp_ns, cmd_mode, v[:j], v[j:2 * j], v[2 * j:],
                        state_seq)


# -- LIDAR ---------------------------------------------------------------------------------
def pack_lidar(scan: LidarScan, first_seq: int) -> list[bytes]:
    """The frame as datagrams of whole rows (seq ``first_seq, first_seq + 1, ...``)."""
    points = np.ascontiguousarray(scan.points, dtype="<f4")
    h, w, _ = points.shape
    fixed = LIDAR_HEAD.size + 56
    rows_per = max(1, (MAX_PAYLOAD - fixed) // (w * 12))
    chunks = -(-h // rows_per)
    pose = np.concatenate([scan.sensor_pos, scan.sensor_quat]).astype("<f8").tobytes()
    out = []
    for c in range(chunks):
        row0 = c * rows_per
        rows = min(rows_per, h - row0)
        head = LIDAR_HEAD.pack(scan.frame_id & 0xFFFFFFFF, h, w, row0, rows, c, chunks)
        out.append(pack(MsgType.LIDAR, first_seq + c, scan.stamp_ns,
                        head + pose + points[row0:row0 + rows].tobytes()))
    return out


class LidarAssembler:
    """Rebuilds frames from LIDAR chunks; a frame is complete when all its chunks arrived.

    A chunk of a frame older than the newest completed one is ignored; at most
    ``max_pending`` incomplete frames are kept (lost chunks never block later frames).
    """

    def __init__(self, max_pending: int = 2) -> None:
        self.max_pending = max_pending
        self.pending: dict[int, dict] = {}
        self.newest_complete = -1
        self.frames_complete = 0
        self.frames_dropped = 0

    def add(self, header: Header, payload: memoryview) -> LidarScan | None:
        if len(payload) < LIDAR_HEAD.size + 56:
            raise ProtocolError("LIDAR payload shorter than its fixed part")
        frame_id, h, w, row0, rows, chunk, chunks = LIDAR_HEAD.unpack_from(payload)
        body = len(payload) - LIDAR_HEAD.size - 56
        if body != rows * w * 12 or row0 + rows > h or chunk >= chunks:
            raise ProtocolError(f"LIDAR chunk {chunk}/{chunks} of frame {frame_id}: rows "
                                f"{row0}+{rows} of {h} x {w} do not match {body} point bytes")
        if frame_id <= self.newest_complete:
            return None
        entry = self.pending.get(frame_id)
        if entry is None or entry["points"].shape != (h, w, 3) or entry["chunks"] != chunks:
            pose = np.frombuffer(payload, dtype="<f8", count=7, offset=LIDAR_HEAD.size)
            entry = {"points": np.full((h, w, 3), np.nan, dtype=np.float32), "seen": set(),
                     "chunks": chunks, "stamp": header.stamp_ns, "pose": pose.copy()}
            self.pending[frame_id] = entry
            while len(self.pending) > self.max_pending:
                self.pending.pop(min(self.pending))
                self.frames_dropped += 1
        pts = np.frombuffer(payload, dtype="<f4", offset=LIDAR_HEAD.size + 56)
        entry["points"][row0:row0 + rows] = pts.reshape(rows, w, 3)
        entry["seen"].add(chunk)
        if len(entry["seen"]) < chunks:
            return None
        del self.pending[frame_id]
        for old in [f for f in self.pending if f < frame_id]:
            del self.pending[old]
            self.frames_dropped += 1
        self.newest_complete = frame_id
        self.frames_complete += 1
        pose = entry["pose"]
        return LidarScan(frame_id, entry["stamp"], entry["points"], pose[:3], pose[3:])


class SeqTracker:
    """Newest sequence number seen per message type; counts gaps (lost) and stale repeats."""

    def __init__(self) -> None:
        self.newest: dict[MsgType, int] = {}
        self.lost = 0
        self.stale = 0
        self.received = 0

    def accept(self, header: Header) -> bool:
        """True if the message is newer than any before of its type."""
        last = self.newest.get(header.type)
        if last is not None and header.seq + RESTART_GAP < last:
            last = None  # far below the newest: the sender restarted its counter
        if last is not None and header.seq <= last:
            self.stale += 1
            return False
        if last is not None:
            self.lost += header.seq - last - 1
        self.newest[header.type] = header.seq
        self.received += 1
        return True
