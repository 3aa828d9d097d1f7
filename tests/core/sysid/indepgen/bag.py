"""A rosbag2 / MCAP bag in the documented sparsetrav log format, written with ``rosbags`` directly.

Topics and types as the format's table gives them: ``/joint_states`` and
``/joint_commands`` (sensor_msgs/JointState), ``/battery`` (BatteryState),
``/lidar/points`` (organized PointCloud2, x y z float32, NaN = no return),
``/lidar/pose`` (PoseStamped, scene frame), ``/sparsetrav/config`` and
``/sparsetrav/scene`` (std_msgs/String). Quaternions arrive as w x y z.
"""

from __future__ import annotations

import pathlib

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

_TYPES = {"/joint_states": "sensor_msgs/msg/JointState",
          "/joint_commands": "sensor_msgs/msg/JointState",
          "/battery": "sensor_msgs/msg/BatteryState",
          "/lidar/points": "sensor_msgs/msg/PointCloud2",
          "/lidar/pose": "geometry_msgs/msg/PoseStamped",
          "/sparsetrav/config": "std_msgs/msg/String",
          "/sparsetrav/scene": "std_msgs/msg/String"}


class Bag:
    """Context manager over one new bag directory; ``write_*`` take header stamps in ns."""

    def __init__(self, path: str | pathlib.Path) -> None:
        self.store = get_typestore(Stores.ROS2_HUMBLE)
        self.t = self.store.types
        self.writer = Writer(pathlib.Path(path), version=9, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        self.conns = {topic: self.writer.add_connection(topic, kind, typestore=self.store)
                      for topic, kind in _TYPES.items()}

    def __enter__(self) -> Bag:
        return self

    def __exit__(self, *exc) -> None:
        self.writer.close()

    def _put(self, topic: str, msg, log_ns: int) -> None:
        self.writer.write(self.conns[topic], int(log_ns),
                          self.store.serialize_cdr(msg, _TYPES[topic]))

    def _header(self, ns: int, frame: str = ""):
        stamp = self.t["builtin_interfaces/msg/Time"](sec=int(ns // 10**9),
                                                     nanosec=int(ns % 10**9))
        return self.t["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)

    def text(self, topic: str, ns: int, text: str) -> None:
        self._put(topic, self.t["std_msgs/msg/String"](data=text), ns)

    def joints(self, topic: str, ns: int, names, q, qd=None, effort=None,
               log_ns: int | None = None) -> None:
        f64 = lambda x: np.zeros(0) if x is None else np.asarray(x, np.float64)  # noqa: E731
        msg = self.t["sensor_msgs/msg/JointState"](header=self._header(ns), name=list(names),
                                                   position=f64(q), velocity=f64(qd),
                                                   effort=f64(effort))
        self._put(topic, msg, ns if log_ns is None else log_ns)

    def battery(self, ns: int, volts: float, log_ns: int | None = None) -> None:
        nan = float("nan")
        msg = self.t["sensor_msgs/msg/BatteryState"](
            header=self._header(ns), voltage=float(volts), temperature=nan, current=nan,
            charge=nan, capacity=nan, design_capacity=nan, percentage=nan,
            power_supply_status=0, power_supply_health=0, power_supply_technology=0,
            present=True, cell_voltage=np.zeros(0, np.float32),
            cell_temperature=np.zeros(0, np.float32), location="", serial_number="")
        self._put("/battery", msg, ns if log_ns is None else log_ns)

    def pose(self, ns: int, pos, wxyz) -> None:
        t = self.t
        w, x, y, z = (float(c) for c in wxyz)
        pose = t["geometry_msgs/msg/Pose"](
            position=t["geometry_msgs/msg/Point"](x=float(pos[0]), y=float(pos[1]),
                                                  z=float(pos[2])),
            orientation=t["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w))
        self._put("/lidar/pose", t["geometry_msgs/msg/PoseStamped"](
            header=self._header(ns, "world"), pose=pose), ns)

    def cloud(self, ns: int, xyz: np.ndarray) -> None:
        t = self.t
        h, w = xyz.shape[:2]
        fields = [t["sensor_msgs/msg/PointField"](name=n, offset=4 * i, datatype=7, count=1)
                  for i, n in enumerate("xyz")]
        data = np.ascontiguousarray(xyz, dtype="<f4").reshape(-1).view(np.uint8).copy()
        self._put("/lidar/points", t["sensor_msgs/msg/PointCloud2"](
            header=self._header(ns, "e1r"), height=h, width=w, fields=fields,
            is_bigendian=False, point_step=12, row_step=12 * w, data=data, is_dense=False), ns)
