"""``read_log``: a sparsetrav log (rosbag2, MCAP) into a typed :class:`RobotLog` of numpy arrays."""

from __future__ import annotations

import pathlib
from collections import defaultdict
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import yaml

from sparsetrav.core.logs import messages as m
from sparsetrav.core.logs.mcap_scan import scan_mcap
from sparsetrav.core.logs.topics import (
    BATTERY,
    CONFIG,
    IMU,
    JOINT_COMMANDS,
    JOINT_STATES,
    LIDAR_POINTS,
    LIDAR_POSE,
    REQUIRED_TOPICS,
    SCENE,
    TOPIC_TYPES,
    LogFormatError,
    load_topic_map,
)


@dataclass
class RobotLog:
    """One log as arrays. Times are seconds since ``t0_ns`` (the first joint-state stamp).

    J joints (``joint_names`` order), T joint states, C commands, B battery
    samples, I IMU samples, F lidar frames (H x W organized), P lidar poses.

    Attributes:
        path: the bag directory (or .mcap file) read.
        truncated: the bag was never closed (read by scanning its chunks).
        joint_names: ``(J,)`` names, robot names after the topic map's renames.
        t0_ns: absolute time of ``t == 0``, ns.
        t, q, qd, effort: ``(T,)`` s; ``(T, J)`` rad, rad/s, N·m (effort = estimated torque;
            NaN-filled when the log has none).
        cmd_t, cmd_q: ``(C,)`` s; ``(C, J)`` rad PD targets.
        battery_t, voltage, current: ``(B,)`` s, V, A (current NaN when not measured).
        imu_t, imu_quat, imu_gyro, imu_accel: ``(I,)`` s; ``(I, 4)`` w x y z; ``(I, 3)`` rad/s;
            ``(I, 3)`` m/s².
        lidar_t, lidar_xyz: ``(F,)`` s; ``(F, H, W, 3)`` float32 sensor frame, NaN = no return.
        pose_t, pose_pos, pose_quat: ``(P,)`` s; ``(P, 3)`` m; ``(P, 4)`` w x y z (scene frame).
        config_yaml, config: the ``/sparsetrav/config`` text and its parsed mapping.
        scene_xml: the ``/sparsetrav/scene`` MJCF, or ``None``.
        counts: canonical topic -> number of messages read.
    """

    path: pathlib.Path
    truncated: bool
    joint_names: tuple[str, ...]
    t0_ns: int
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    effort: np.ndarray
    cmd_t: np.ndarray
    cmd_q: np.ndarray
    battery_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    voltage: np.ndarray = field(default_factory=lambda: np.zeros(0))
    current: np.ndarray = field(default_factory=lambda: np.zeros(0))
    imu_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    imu_quat: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    imu_gyro: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    imu_accel: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    lidar_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    lidar_xyz: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 0, 3), np.float32))
    pose_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    pose_pos: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    pose_quat: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    config_yaml: str | None = None
    config: dict = field(default_factory=dict)
    scene_xml: str | None = None
    counts: dict[str, int] = field(default_factory=dict)

    @property
    def duration(self) -> float:
        """Seconds covered by the joint states."""
        return float(self.t[-1] - self.t[0]) if self.t.size else 0.0

    @property
    def has_effort(self) -> bool:
        return bool(np.isfinite(self.effort).any())


def _raw_messages(path: pathlib.Path) -> tuple[list[tuple[str, str, int, bytes]], bool]:
    """(topic, type, log time, CDR) of every message, and whether the bag was left unclosed."""
    from rosbags.rosbag2 import Reader
    from rosbags.rosbag2.errors import ReaderError

    if not path.exists():
        raise LogFormatError(f"log {path}: no such file or directory; pass a rosbag2 bag "
                             "directory (metadata.yaml + .mcap) or an .mcap file")
    if path.is_dir() and (path / "metadata.yaml").is_file():
        try:
            with Reader(path) as reader:
                return [(c.topic, c.msgtype, ts, bytes(raw))
                        for c, ts, raw in reader.messages()], False
        except ReaderError:
            pass  # torn or foreign storage: fall through to the chunk scan
    files = sorted(path.glob("*.mcap")) if path.is_dir() else [path]
    if not files:
        raise LogFormatError(f"log {path}: no .mcap file found; a sparsetrav log is a rosbag2 "
                             "bag with MCAP storage (sqlite3 bags: convert with `rosbags-convert`)")
    out: list[tuple[str, str, int, bytes]] = []
    complete = True
    for file in files:
        try:
            scan = scan_mcap(file)
        except ValueError as err:
            raise LogFormatError(f"log {path}: {err}") from None
        complete &= scan.complete
        out += [(*scan.channels.get(cid, ("?", "?")), ts, raw) for cid, ts, raw in scan.messages]
    return out, (not complete) or not (path / "metadata.yaml").is_file()


def _stamp(msg: Any, log_ns: int) -> int:
    stamp = m.stamp_of(msg)
    return stamp if stamp > 0 else log_ns  # a zero header stamp: fall back to the bag time


def _joint_rows(msgs: list[tuple[int, Any]], names: tuple[str, ...], topic: str,
                fields: tuple[str, ...], rename) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Sorted stamps and ``(T, J)`` arrays of JointState ``fields``, reordered to ``names``."""
    stamps = np.array([s for s, _ in msgs], dtype=np.int64)
    out = {f: np.full((len(msgs), len(names)), np.nan) for f in fields}
    index = {n: i for i, n in enumerate(names)}
    for row, (_, msg) in enumerate(msgs):
        got = [rename(n) for n in msg.name]
        if set(got) != set(names):
            missing, extra = sorted(set(names) - set(got)), sorted(set(got) - set(names))
            raise LogFormatError(
                f"log {topic} message {row}: joint names differ from the expected set "
                f"(missing {missing}, unexpected {extra}); rename them with a topic map "
                "'joints:' section or record the robot's own joint names")
        cols = np.array([index[n] for n in got])
        for f in fields:
            values = np.asarray(getattr(msg, f), dtype=np.float64)
            if values.size == 0:
                continue
            if values.size != len(got):
                raise LogFormatError(f"log {topic} message {row}: {values.size} {f} values for "
                                     f"{len(got)} names; JointState arrays must match 'name'")
            out[f][row, cols] = values
    order = np.argsort(stamps, kind="stable")  # timestamp jitter may reorder neighbours
    return stamps[order], {f: v[order] for f, v in out.items()}


def read_log(path: str | pathlib.Path, topic_map: Any = None,
             expected_joints: tuple[str, ...] | list[str] | None = None) -> RobotLog:
    """Read a log into a :class:`RobotLog`.

    Args:
        path: bag directory (or its .mcap file); a bag left unclosed by a crash is
            read up to its last complete chunk (``RobotLog.truncated``).
        topic_map: YAML path, mapping or :class:`TopicMap` (canonical -> bag topic,
            joint renames).
        expected_joints: the robot's joint names; when given the log must carry
            exactly these and the arrays come back in this order.

    Raises:
        LogFormatError: naming what is wrong (missing topic, wrong type, unmatched
            joints, empty or unreadable bag) and what was expected.
    """
    path = pathlib.Path(path)
    tmap = load_topic_map(topic_map)
    raw, truncated = _raw_messages(path)
    if not raw:
        raise LogFormatError(f"log {path}: the bag holds no messages (empty, or truncated before "
                             "its first chunk was flushed)")
    canonical_of = tmap.canonical_of()
    present = sorted({topic for topic, *_ in raw})
    # A lidar-only log (a sensor test without the robot's joints) is read too: only the
    # lidar channel can replay it. A log with one of the joint topics must have both.
    lidar_only = (tmap.actual(LIDAR_POINTS) in present
                  and not any(tmap.actual(c) in present for c in REQUIRED_TOPICS))
    for canonical in () if lidar_only else REQUIRED_TOPICS:
        if tmap.actual(canonical) not in present:
            raise LogFormatError(
                f"log {path}: topic {tmap.actual(canonical)!r} (canonical {canonical}, "
                f"{TOPIC_TYPES[canonical]}) is missing; the bag has {present}. Map it with "
                f"--topic-map (e.g. 'topics: {{{canonical}: /your/topic}}')")
    store = m.typestore()
    decoded: dict[str, list[tuple[int, Any]]] = defaultdict(list)
    for topic, msgtype, log_ns, data in raw:
        canonical = canonical_of.get(topic)
        if canonical is None:
            continue
        if msgtype != TOPIC_TYPES[canonical]:
            raise LogFormatError(f"log {path}: topic {topic!r} carries {msgtype}; "
                                 f"{TOPIC_TYPES[canonical]} is expected for {canonical}")
        msg = store.deserialize_cdr(data, msgtype)
        stamp = log_ns if msgtype == "std_msgs/msg/String" else _stamp(msg, log_ns)
        decoded[canonical].append((stamp, msg))

    if lidar_only:
        return _finish(_lidar_only_log(path, truncated, decoded, expected_joints), decoded,
                       path)
    states = decoded[JOINT_STATES]
    first = [tmap.joint(n) for n in states[0][1].name]
    names = tuple(expected_joints) if expected_joints is not None else tuple(first)
    if expected_joints is not None and set(first) != set(names):
        missing, extra = sorted(set(names) - set(first)), sorted(set(first) - set(names))
        raise LogFormatError(
            f"log {path}: {JOINT_STATES} joint names do not match the robot: missing {missing}, "
            f"not in the robot {extra}. Add a 'joints:' section to the topic map "
            "(log name -> robot name)")
    stamps, js = _joint_rows(states, names, JOINT_STATES, ("position", "velocity", "effort"),
                             tmap.joint)
    t0 = int(stamps[0])
    sec = lambda s: (np.asarray(s, dtype=np.int64) - t0) * 1e-9  # noqa: E731
    cstamps, cmd = _joint_rows(decoded[JOINT_COMMANDS], names, JOINT_COMMANDS, ("position",),
                               tmap.joint)
    log = RobotLog(path=path, truncated=truncated, joint_names=names, t0_ns=t0, t=sec(stamps),
                   q=js["position"], qd=js["velocity"], effort=js["effort"], cmd_t=sec(cstamps),
                   cmd_q=cmd["position"], counts={k: len(v) for k, v in decoded.items()})
    if np.isnan(log.q).any():
        raise LogFormatError(f"log {path}: {JOINT_STATES} has messages without positions; "
                             "position is required in every joint state")
    return _finish(log, decoded, path)


def _lidar_only_log(path, truncated, decoded, expected_joints) -> RobotLog:
    """A :class:`RobotLog` without joint states (empty joint arrays, t0 = first frame)."""
    names = tuple(expected_joints or ())
    j = len(names)
    stamps = [s for s, _ in decoded[LIDAR_POINTS]]
    return RobotLog(path=path, truncated=truncated, joint_names=names, t0_ns=int(min(stamps)),
                    t=np.zeros(0), q=np.zeros((0, j)), qd=np.zeros((0, j)),
                    effort=np.zeros((0, j)), cmd_t=np.zeros(0), cmd_q=np.zeros((0, j)),
                    counts={k: len(v) for k, v in decoded.items()})


def _finish(log: RobotLog, decoded: dict, path: pathlib.Path) -> RobotLog:
    """The other topics (battery, IMU, lidar, pose, config, scene) into ``log``."""
    t0 = log.t0_ns
    sec = lambda s: (np.asarray(s, dtype=np.int64) - t0) * 1e-9  # noqa: E731


    def sorted_msgs(topic: str) -> list[tuple[int, Any]]:
        return sorted(decoded.get(topic, []), key=lambda x: x[0])

    if bat := sorted_msgs(BATTERY):
        log.battery_t = sec([s for s, _ in bat])
        log.voltage = np.array([x.voltage for _, x in bat], dtype=np.float64)
        log.current = np.array([x.current for _, x in bat], dtype=np.float64)
    if imu := sorted_msgs(IMU):
        log.imu_t = sec([s for s, _ in imu])
        log.imu_quat = np.stack([m.quat_wxyz(x.orientation) for _, x in imu])
        log.imu_gyro = np.stack([m.vec3(x.angular_velocity) for _, x in imu])
        log.imu_accel = np.stack([m.vec3(x.linear_acceleration) for _, x in imu])
    if clouds := sorted_msgs(LIDAR_POINTS):
        frames = []
        for i, (_, x) in enumerate(clouds):
            try:
                frames.append(m.pointcloud_xyz(x))
            except ValueError as err:
                raise LogFormatError(f"log {path}: {LIDAR_POINTS} frame {i}: {err}") from None
        shapes = sorted({f.shape for f in frames})
        if len(shapes) > 1:
            raise LogFormatError(f"log {path}: {LIDAR_POINTS} frames have shapes {shapes}; an "
                                 "organized cloud of one fixed shape (144 x 192) is expected")
        log.lidar_t = sec([s for s, _ in clouds])
        log.lidar_xyz = np.stack(frames)
    if poses := sorted_msgs(LIDAR_POSE):
        log.pose_t = sec([s for s, _ in poses])
        log.pose_pos = np.stack([m.vec3(x.pose.position) for _, x in poses])
        log.pose_quat = np.stack([m.quat_wxyz(x.pose.orientation) for _, x in poses])
    if cfg := decoded.get(CONFIG):
        log.config_yaml = cfg[-1][1].data
        try:
            parsed = yaml.safe_load(log.config_yaml) or {}
        except yaml.YAMLError as err:
            raise LogFormatError(f"log {path}: {CONFIG} is not valid YAML ({err})") from None
        log.config = parsed if isinstance(parsed, dict) else {}
    if scene := decoded.get(SCENE):
        log.scene_xml = scene[-1][1].data
    return log
