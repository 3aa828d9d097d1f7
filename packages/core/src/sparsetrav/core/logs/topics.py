"""Topic names, message types and the YAML topic map of a sparsetrav log (DESIGN, "Measured data").

A topic map remaps the canonical topic names to what a robot actually
publishes, and optionally renames joints, e.g.::

    topics:
      /joint_states: /pm01/joint_states
      /lidar/points: /rslidar_points
    joints:                      # log name -> robot joint name
      left_hip_pitch: J00_HIP_PITCH_L

A flat mapping (``/joint_states: /pm01/joint_states``) is read as ``topics``.
"""

from __future__ import annotations

import pathlib
from collections.abc import Mapping
from dataclasses import dataclass, field

import yaml


class LogFormatError(ValueError):
    """A log (or topic map) does not have the expected form; the message names what and the fix."""


JOINT_STATES = "/joint_states"
JOINT_COMMANDS = "/joint_commands"
BATTERY = "/battery"
IMU = "/imu"
LIDAR_POINTS = "/lidar/points"
LIDAR_POSE = "/lidar/pose"
CONFIG = "/sparsetrav/config"
SCENE = "/sparsetrav/scene"

TOPIC_TYPES: dict[str, str] = {
    JOINT_STATES: "sensor_msgs/msg/JointState",
    JOINT_COMMANDS: "sensor_msgs/msg/JointState",
    BATTERY: "sensor_msgs/msg/BatteryState",
    IMU: "sensor_msgs/msg/Imu",
    LIDAR_POINTS: "sensor_msgs/msg/PointCloud2",
    LIDAR_POSE: "geometry_msgs/msg/PoseStamped",
    CONFIG: "std_msgs/msg/String",
    SCENE: "std_msgs/msg/String",
}
"""Canonical topic -> ROS 2 message type."""

REQUIRED_TOPICS = (JOINT_STATES, JOINT_COMMANDS)
"""Topics without which no channel can be replayed."""


@dataclass(frozen=True)
class TopicMap:
    """Canonical topic -> topic in the bag, and log joint name -> robot joint name.

    Attributes:
        topics: overrides of the canonical names (missing keys keep the default).
        joints: renames applied to JointState ``name`` fields on reading.
    """

    topics: Mapping[str, str] = field(default_factory=dict)
    joints: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        unknown = sorted(set(self.topics) - set(TOPIC_TYPES))
        if unknown:
            raise LogFormatError(f"topic map: unknown canonical topic(s) {unknown}; the keys must "
                                 f"be among {sorted(TOPIC_TYPES)}")

    def actual(self, canonical: str) -> str:
        """The bag topic that carries ``canonical``."""
        return self.topics.get(canonical, canonical)

    def canonical_of(self) -> dict[str, str]:
        """Bag topic -> canonical topic."""
        return {self.actual(c): c for c in TOPIC_TYPES}

    def joint(self, name: str) -> str:
        return self.joints.get(name, name)


def load_topic_map(source: str | pathlib.Path | Mapping | TopicMap | None) -> TopicMap:
    """A :class:`TopicMap` from a YAML file path, a mapping, or ``None`` (the defaults)."""
    if source is None:
        return TopicMap()
    if isinstance(source, TopicMap):
        return source
    if isinstance(source, str | pathlib.Path):
        path = pathlib.Path(source)
        if not path.is_file():
            raise LogFormatError(f"topic map {path}: no such file; pass a YAML file with "
                                 "'topics:' (canonical -> bag topic) and optional 'joints:'")
        data = yaml.safe_load(path.read_text()) or {}
    else:
        data = dict(source)
    if not isinstance(data, Mapping):
        raise LogFormatError(f"topic map: expected a YAML mapping, got {type(data).__name__}")
    if "topics" not in data and "joints" not in data:
        data = {"topics": data}
    extra = sorted(set(data) - {"topics", "joints"})
    if extra:
        raise LogFormatError(f"topic map: unknown key(s) {extra}; use 'topics' and 'joints'")
    topics, joints = data.get("topics") or {}, data.get("joints") or {}
    for label, value in (("topics", topics), ("joints", joints)):
        if not isinstance(value, Mapping) or not all(
                isinstance(k, str) and isinstance(v, str) for k, v in value.items()):
            raise LogFormatError(f"topic map: '{label}' must map strings to strings")
    return TopicMap(topics=dict(topics), joints=dict(joints))
