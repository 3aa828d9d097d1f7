"""``LogWriter``: a rosbag2 bag (MCAP storage) in the sparsetrav log format, flushed in chunks.

Crash safety. rosbags' MCAP writer buffers records in a pending chunk and
writes it out only when it passes 1 MiB; the summary, footer and
``metadata.yaml`` are written by ``close()``. :meth:`LogWriter.flush` closes
the pending chunk early (a complete, self-contained MCAP chunk record with its
message index) and fsyncs the file, so a process killed with SIGKILL leaves a
file whose every flushed chunk is intact; :func:`sparsetrav.core.logs.read_log`
reads such a bag by scanning its chunks (it has no footer and no
``metadata.yaml``). ``flush_interval_s`` flushes automatically from ``write``
when that much wall time has passed since the last flush.
"""

from __future__ import annotations

import os
import pathlib
import time
from typing import Any

import numpy as np

from sparsetrav.core.logs import messages as m
from sparsetrav.core.logs.topics import (
    BATTERY,
    CONFIG,
    IMU,
    JOINT_COMMANDS,
    JOINT_STATES,
    LIDAR_POINTS,
    LIDAR_POSE,
    SCENE,
    TOPIC_TYPES,
    TopicMap,
    load_topic_map,
)


class LogWriter:
    """Writes one bag directory ``path`` (must not exist), topic names per the topic map.

    Use as a context manager, or call :meth:`close`. Every ``write_*`` takes the
    measurement time ``stamp_ns`` (header stamp); the bag's receive time is the
    same unless ``receive_ns`` is given.

    Args:
        path: bag directory to create (holds ``<name>.mcap`` and, after close,
            ``metadata.yaml``).
        topic_map: remapping of canonical topics (path, mapping or TopicMap).
        compression: ``"zstd"`` (chunk compression) or ``"none"``.
        flush_interval_s: wall-clock seconds between automatic flushes; ``None``
            flushes only on :meth:`flush` and close.
    """

    def __init__(self, path: str | pathlib.Path, *, topic_map: Any = None,
                 compression: str = "zstd", flush_interval_s: float | None = 1.0) -> None:
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.rosbag2.enums import CompressionFormat, CompressionMode

        if compression not in ("zstd", "none"):
            raise ValueError(f"LogWriter.compression={compression!r}: use 'zstd' or 'none'")
        self.path = pathlib.Path(path)
        self.topic_map: TopicMap = load_topic_map(topic_map)
        self.flush_interval_s = flush_interval_s
        self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        if compression == "zstd":
            self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        self._writer.open()
        self._store = m.typestore()
        # All connections up front: their schema/channel records then sit in the first
        # chunk, so every flushed prefix of the file can be decoded on its own.
        self._conns = {c: self._writer.add_connection(self.topic_map.actual(c), t,
                                                      typestore=self._store)
                       for c, t in TOPIC_TYPES.items()}
        self._last_flush = time.monotonic()
        self._closed = False
        self.flush()

    # -- writing ---------------------------------------------------------------

    def _write(self, canonical: str, msg: Any, stamp_ns: int, receive_ns: int | None) -> None:
        if self._closed:
            raise RuntimeError(f"LogWriter({self.path}): write after close")
        data = self._store.serialize_cdr(msg, TOPIC_TYPES[canonical])
        self._writer.write(self._conns[canonical], int(stamp_ns if receive_ns is None
                                                       else receive_ns), data)
        if (self.flush_interval_s is not None
                and time.monotonic() - self._last_flush >= self.flush_interval_s):
            self.flush()

    def write_joint_state(self, stamp_ns: int, names: list[str], position: np.ndarray,
                          velocity: np.ndarray, effort: np.ndarray,
                          receive_ns: int | None = None) -> None:
        """``/joint_states``: ``(J,)`` rad, rad/s, N·m (effort = estimated torque)."""
        self._write(JOINT_STATES, m.joint_state(stamp_ns, names, position, velocity, effort),
                    stamp_ns, receive_ns)

    def write_joint_command(self, stamp_ns: int, names: list[str], position: np.ndarray,
                            receive_ns: int | None = None) -> None:
        """``/joint_commands``: PD targets ``(J,)`` rad."""
        self._write(JOINT_COMMANDS, m.joint_state(stamp_ns, names, position), stamp_ns,
                    receive_ns)

    def write_battery(self, stamp_ns: int, voltage: float, current: float = float("nan"),
                      receive_ns: int | None = None) -> None:
        """``/battery``: voltage V, current A (NaN when not measured)."""
        self._write(BATTERY, m.battery_state(stamp_ns, voltage, current), stamp_ns, receive_ns)

    def write_imu(self, stamp_ns: int, quat_wxyz: np.ndarray, gyro: np.ndarray,
                  accel: np.ndarray, receive_ns: int | None = None) -> None:
        """``/imu``: orientation (w, x, y, z), angular velocity rad/s, acceleration m/s²."""
        self._write(IMU, m.imu(stamp_ns, quat_wxyz, gyro, accel), stamp_ns, receive_ns)

    def write_lidar(self, stamp_ns: int, xyz: np.ndarray, receive_ns: int | None = None) -> None:
        """``/lidar/points``: organized ``(144, 192, 3)`` x y z float32, NaN: none."""
        self._write(LIDAR_POINTS, m.pointcloud(stamp_ns, xyz), stamp_ns, receive_ns)

    def write_lidar_pose(self, stamp_ns: int, pos: np.ndarray, quat_wxyz: np.ndarray,
                         receive_ns: int | None = None) -> None:
        """``/lidar/pose``: sensor pose in the scene frame (m; w, x, y, z)."""
        self._write(LIDAR_POSE, m.pose_stamped(stamp_ns, pos, quat_wxyz), stamp_ns, receive_ns)

    def write_config(self, stamp_ns: int, yaml_text: str) -> None:
        """``/sparsetrav/config``: YAML of the robot config in force."""
        self._write(CONFIG, m.string(yaml_text), stamp_ns, None)

    def write_scene(self, stamp_ns: int, mjcf_xml: str) -> None:
        """``/sparsetrav/scene``: the static scene as MJCF."""
        self._write(SCENE, m.string(mjcf_xml), stamp_ns, None)

    # -- durability ------------------------------------------------------------

    def flush(self) -> None:
        """Write the pending chunk out as a complete MCAP chunk and fsync the file."""
        storage = self._writer.storage
        if storage is None or self._closed:
            return
        if storage.chunk.bio.tell():
            storage.close_chunk()
        storage.bio.flush()
        os.fsync(storage.bio.fileno())
        self._last_flush = time.monotonic()

    def close(self) -> None:
        """Finish the bag: last chunk, MCAP summary and footer, ``metadata.yaml``."""
        if not self._closed:
            self._writer.close()
            self._closed = True

    def __enter__(self) -> LogWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
