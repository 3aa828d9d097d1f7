"""The deploy recorder: every tick into the project's rosbag2/MCAP log, off the control thread.

Built on :class:`sparsetrav.core.logs.LogWriter` (the log format of DESIGN,
"Measured data"). The control loop only puts each :class:`TickRecord` on a
queue; a writer thread serializes it: ``/joint_states``, ``/imu`` and
``/battery`` once per new robot state, ``/joint_commands`` once per command,
``/lidar/points`` and ``/lidar/pose`` once per new lidar frame (as the robot
sent it: native 144 × 192 or decimated 36 × 48), and at the first state
``/sparsetrav/config`` (YAML: robot, gains, default pose, limits, policy,
supervisor thresholds, package version) and ``/sparsetrav/scene`` (MJCF, when
the robot is a simulation that sent it).

Stamps are the robot's clock: a state's own stamp; a command is stamped with
its state's stamp plus the loop's state-to-command time (kept strictly
increasing, so a command sent while no new state arrives still sorts after
the one before).

Crash safety: the thread flushes every ``flush_interval_s`` (a complete MCAP
chunk + fsync, :meth:`LogWriter.flush`), so a SIGKILL loses at most that much.
Supervisor trips also go to ``events.jsonl`` beside the bag, one fsynced JSON
line each.
"""

from __future__ import annotations

import importlib.metadata as md
import json
import logging
import os
import pathlib
import queue
import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np
import yaml

from sparsetrav.core.logs import LogWriter
from sparsetrav.hardware.pm01.deploy.messages import RobotInfo

log = logging.getLogger(__name__)
BAG_DIR = "bag"
EVENTS_FILE = "events.jsonl"


@dataclass(frozen=True)
class RecorderConfig:
    flush_interval_s: float = 0.5  # at most this much is lost to a crash [s]
    compression: str = "zstd"  # MCAP chunk compression: zstd or none
    topic_map: str | None = None  # YAML topic map (remaps topic names)
    max_queue: int = 5000  # ticks buffered before the loop drops records (never blocks)


class Recorder:
    """Writes ``out_dir/bag`` (the rosbag2 directory) and ``out_dir/events.jsonl``.

    ``on_flush(counts)`` is called after every flush with the number of messages
    per canonical topic made durable so far.
    """

    def __init__(self, out_dir: str | pathlib.Path, config: RecorderConfig | None = None,
                 on_flush: Callable[[dict[str, int]], None] | None = None) -> None:
        self.config = cfg = config or RecorderConfig()
        self.out_dir = pathlib.Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.bag_path = self.out_dir / BAG_DIR
        self.writer = LogWriter(self.bag_path, topic_map=cfg.topic_map,
                                compression=cfg.compression, flush_interval_s=None)
        self.events = (self.out_dir / EVENTS_FILE).open("a")
        self.on_flush = on_flush
        self.counts: dict[str, int] = {}
        self.dropped = 0  # ticks the full queue turned away
        self.bad_records = 0  # ticks whose data could not be serialized
        self._last_flush = time.monotonic()
        self._queue: queue.Queue = queue.Queue(maxsize=cfg.max_queue)
        self._header: dict | None = None
        self._joint_names: list[str] = []
        self._last_state_seq: int | None = None
        self._last_cmd_stamp = -1
        self._thread = threading.Thread(target=self._run, name="deploy-recorder", daemon=True)
        self._thread.start()

    # -- control-thread side (cheap) -----------------------------------------------------
    def begin(self, info: RobotInfo, robot, meta, extra: dict | None = None) -> None:
        """Remember the session's config (written with the first state's stamp)."""
        self._joint_names = list(robot.joint_names)
        config = {
            "robot": robot.name, "connected_robot": info.robot,
            "model_version": _version("sparsetrav-hardware-pm01"),
            "joint_names": list(robot.joint_names), "held_joints": list(robot.held_joints),
            "kp": np.asarray(meta.kp).tolist(), "kd": np.asarray(meta.kd).tolist(),
            "default_pos": np.asarray(robot.default_pos).tolist(),
            "action_offset": list(meta.action_offset), "action_scale": list(meta.action_scale),
            "pos_lower": np.asarray(robot.pos_lower).tolist(),
            "pos_upper": np.asarray(robot.pos_upper).tolist(),
            "control_rate_hz": robot.control_rate_hz, "lidar": asdict(robot.lidar),
            "lidar_grid_sent": info.lidar_grid,
            "policy": {"task": meta.task, "policy": meta.policy, "robot": meta.robot},
            **(extra or {}),
        }
        self._header = {"config": yaml.safe_dump(config, sort_keys=False),
                        "scene": info.scene_mjcf}

    def record(self, record) -> None:
        try:
            self._queue.put_nowait(("tick", record))
        except queue.Full:  # never block the control loop; count what was lost
            self.dropped += 1

    def close(self) -> None:
        self._queue.put(("close", None))
        self._thread.join(timeout=30.0)
        self.events.close()

    # -- writer thread --------------------------------------------------------------------
    def _run(self) -> None:
        interval = self.config.flush_interval_s
        try:
            while True:
                try:
                    kind, item = self._queue.get(timeout=interval)
                except queue.Empty:
                    self._flush()
                    continue
                if kind == "close":
                    break
                try:
                    self._write_tick(item)
                except (ValueError, TypeError) as exc:  # e.g. a malformed state: skip it
                    self.bad_records += 1
                    log.debug("tick %s not recorded: %s", item.tick, exc)
                if time.monotonic() - self._last_flush >= interval:
                    self._flush()
            self._flush()
            self.writer.close()
        except Exception:  # a dead recorder must not take the robot down with it
            log.exception("recorder failed; the log ends at its last flush")

    def _flush(self) -> None:
        self.writer.flush()
        self._last_flush = time.monotonic()
        if self.on_flush is not None:
            self.on_flush(dict(self.counts))

    def _count(self, topic: str) -> None:
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def _write_event(self, item: dict) -> None:
        self.events.write(json.dumps(item) + "\n")
        self.events.flush()
        os.fsync(self.events.fileno())

    def _write_tick(self, rec) -> None:
        w, names = self.writer, self._joint_names
        state = rec.state
        if state is not None and state.seq != self._last_state_seq:
            self._last_state_seq = state.seq
            stamp = int(state.stamp_ns)
            if self._header is not None:
                w.write_config(stamp, self._header["config"])
                self._count("/sparsetrav/config")
                if self._header["scene"]:
                    w.write_scene(stamp, self._header["scene"])
                    self._count("/sparsetrav/scene")
                self._header = None
            w.write_joint_state(stamp, names, state.q, state.qd, state.tau)
            w.write_imu(stamp, state.imu_quat, state.imu_gyro, state.imu_acc)
            w.write_battery(stamp, state.voltage, state.current)
            for topic in ("/joint_states", "/imu", "/battery"):
                self._count(topic)
        if rec.scan is not None:
            scan = rec.scan
            w.write_lidar(int(scan.stamp_ns), np.asarray(scan.points, dtype=np.float32))
            self._count("/lidar/points")
            if np.isfinite(scan.sensor_pos).all() and np.isfinite(scan.sensor_quat).all():
                w.write_lidar_pose(int(scan.stamp_ns), scan.sensor_pos, scan.sensor_quat)
                self._count("/lidar/pose")
        if rec.command is not None and state is not None:
            stamp = max(int(state.stamp_ns) + round(rec.loop_s * 1e9), self._last_cmd_stamp + 1)
            self._last_cmd_stamp = stamp
            w.write_joint_command(stamp, names, rec.command.q_target)
            self._count("/joint_commands")
        if rec.trip is not None:
            self._write_event({"tick": rec.tick, "time_s": rec.time_s, "fault": rec.trip.fault,
                               "detail": rec.trip.detail})


def _version(dist: str) -> str:
    try:
        return md.version(dist)
    except md.PackageNotFoundError:
        return "unknown"
