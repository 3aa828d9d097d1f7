"""The sparsetrav log format: a rosbag2 bag with MCAP storage (DESIGN, "Measured data").

Written and read with ``rosbags`` (no ROS install), so ``ros2 bag record`` on the
robot and the project's own recorder produce the same thing.

Topics (canonical names; a YAML topic map remaps them, see :mod:`.topics`):

==========================  ==============================  ===============================
topic                       type                            content
==========================  ==============================  ===============================
``/joint_states``           sensor_msgs/JointState          position rad, velocity rad/s,
                                                            effort = estimated torque N·m
``/joint_commands``         sensor_msgs/JointState          position = PD target rad
``/battery``                sensor_msgs/BatteryState        voltage V, current A
``/imu``                    sensor_msgs/Imu                 orientation, gyro, acceleration
``/lidar/points``           sensor_msgs/PointCloud2         organized 144 x 192, x y z
                                                            float32 sensor frame, NaN = none
``/lidar/pose``             geometry_msgs/PoseStamped       sensor pose in the scene frame
``/sparsetrav/config``      std_msgs/String                 YAML of the robot config in force
``/sparsetrav/scene``       std_msgs/String                 the static scene as MJCF
==========================  ==============================  ===============================

Public API:

* ``LogWriter(path, topic_map=None, compression="zstd", flush_interval_s=1.0)`` —
  context manager; ``write_joint_state(stamp_ns, names, q, qd, effort)``,
  ``write_joint_command(stamp_ns, names, q_target)``, ``write_battery(stamp_ns, V, A)``,
  ``write_imu(stamp_ns, quat_wxyz, gyro, accel)``, ``write_lidar(stamp_ns, xyz(H, W, 3))``,
  ``write_lidar_pose(stamp_ns, pos, quat_wxyz)``, ``write_config(stamp_ns, yaml_text)``,
  ``write_scene(stamp_ns, mjcf)``; ``flush()`` makes everything written so far durable
  (a complete MCAP chunk + fsync): after a SIGKILL the bag reads back up to the last
  flush. ``close()`` writes the summary and ``metadata.yaml``. Recorders: call
  ``flush()`` at least every second (the default ``flush_interval_s`` does it from
  ``write_*``) and before any risky operation.
* ``read_log(path, topic_map=None, expected_joints=None) -> RobotLog`` — typed arrays
  (see :class:`RobotLog` for shapes); an unclosed bag is read by scanning its chunks
  (``RobotLog.truncated`` is then true).
* ``LogFormatError`` (a ``ValueError``) — raised for bad input, naming what is
  wrong and what was expected.
* ``TopicMap`` / ``load_topic_map(path | mapping | None)``, ``TOPIC_TYPES``,
  ``REQUIRED_TOPICS`` and the topic-name constants.
"""

from sparsetrav.core.logs.reader import RobotLog, read_log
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
    TopicMap,
    load_topic_map,
)
from sparsetrav.core.logs.writer import LogWriter

__all__ = [
    "BATTERY",
    "CONFIG",
    "IMU",
    "JOINT_COMMANDS",
    "JOINT_STATES",
    "LIDAR_POINTS",
    "LIDAR_POSE",
    "REQUIRED_TOPICS",
    "SCENE",
    "TOPIC_TYPES",
    "LogFormatError",
    "LogWriter",
    "RobotLog",
    "TopicMap",
    "load_topic_map",
    "read_log",
]
