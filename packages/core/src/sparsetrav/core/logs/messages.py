"""Build and parse the ROS 2 messages of a log (rosbags' Humble typestore, no ROS install).

Conventions: times are integer nanoseconds; quaternions cross this module as
MuJoCo's (w, x, y, z) and are stored in ROS order (x, y, z, w). Lidar frames
are organized clouds, ``height`` rows (azimuth) x ``width`` columns
(elevation), x y z float32 in the sensor frame, NaN = no return.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

_FLOAT32, _FLOAT64 = 7, 8  # sensor_msgs/PointField datatypes


@lru_cache(maxsize=1)
def typestore() -> Any:
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def _types() -> Any:
    return typestore().types


def header(stamp_ns: int, frame_id: str = "", store: Any = None) -> Any:
    t = (store or typestore()).types
    stamp = t["builtin_interfaces/msg/Time"](sec=int(stamp_ns // 1_000_000_000),
                                             nanosec=int(stamp_ns % 1_000_000_000))
    return t["std_msgs/msg/Header"](stamp=stamp, frame_id=frame_id)


def stamp_of(msg: Any) -> int:
    """The header stamp of ``msg`` in ns."""
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def joint_state(stamp_ns: int, names: list[str], position: np.ndarray,
                velocity: np.ndarray | None = None, effort: np.ndarray | None = None) -> Any:
    """sensor_msgs/JointState; omitted arrays are empty (the ROS convention for 'not given')."""
    empty = np.zeros(0, dtype=np.float64)
    return _types()["sensor_msgs/msg/JointState"](
        header=header(stamp_ns), name=list(names),
        position=np.asarray(position, dtype=np.float64),
        velocity=empty if velocity is None else np.asarray(velocity, dtype=np.float64),
        effort=empty if effort is None else np.asarray(effort, dtype=np.float64))


def battery_state(stamp_ns: int, voltage: float, current: float = float("nan")) -> Any:
    cls = _types()["sensor_msgs/msg/BatteryState"]
    nan = float("nan")
    return cls(header=header(stamp_ns), voltage=float(voltage), temperature=nan,
               current=float(current), charge=nan, capacity=nan, design_capacity=nan,
               percentage=nan, power_supply_status=0, power_supply_health=0,
               power_supply_technology=0, present=True,
               cell_voltage=np.zeros(0, np.float32), cell_temperature=np.zeros(0, np.float32),
               location="", serial_number="")


def _vec3(v: np.ndarray) -> Any:
    return _types()["geometry_msgs/msg/Vector3"](x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _quat(wxyz: np.ndarray) -> Any:
    w, x, y, z = (float(c) for c in wxyz)
    return _types()["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w)


def imu(stamp_ns: int, quat_wxyz: np.ndarray, gyro: np.ndarray, accel: np.ndarray) -> Any:
    cov = np.zeros(9, dtype=np.float64)
    return _types()["sensor_msgs/msg/Imu"](
        header=header(stamp_ns, "imu"), orientation=_quat(quat_wxyz), orientation_covariance=cov,
        angular_velocity=_vec3(gyro), angular_velocity_covariance=cov.copy(),
        linear_acceleration=_vec3(accel), linear_acceleration_covariance=cov.copy())


def pose_stamped(stamp_ns: int, pos: np.ndarray, quat_wxyz: np.ndarray,
                 frame_id: str = "world") -> Any:
    t = _types()
    point = t["geometry_msgs/msg/Point"](x=float(pos[0]), y=float(pos[1]), z=float(pos[2]))
    pose = t["geometry_msgs/msg/Pose"](position=point, orientation=_quat(quat_wxyz))
    return t["geometry_msgs/msg/PoseStamped"](header=header(stamp_ns, frame_id), pose=pose)


def string(text: str) -> Any:
    return _types()["std_msgs/msg/String"](data=str(text))


def pointcloud(stamp_ns: int, xyz: np.ndarray, frame_id: str = "e1r", store: Any = None) -> Any:
    """Organized PointCloud2 from ``xyz`` ``(H, W, 3)`` (sensor frame, m; NaN = no return),
    built from ``store``'s types (default: :func:`typestore`)."""
    xyz = np.asarray(xyz)
    if xyz.ndim != 3 or xyz.shape[-1] != 3:
        raise ValueError(f"lidar frame of shape {xyz.shape}: expected (H, W, 3) x y z")
    t = (store or typestore()).types
    height, width = xyz.shape[:2]
    fields = [t["sensor_msgs/msg/PointField"](name=n, offset=4 * i, datatype=_FLOAT32, count=1)
              for i, n in enumerate("xyz")]
    data = np.ascontiguousarray(xyz, dtype="<f4").reshape(-1).view(np.uint8).copy()
    return t["sensor_msgs/msg/PointCloud2"](
        header=header(stamp_ns, frame_id, store), height=height, width=width, fields=fields,
        is_bigendian=False, point_step=12, row_step=12 * width, data=data, is_dense=False)


def pointcloud_xyz(msg: Any) -> np.ndarray:
    """``(H, W, 3)`` float32 x y z of an organized PointCloud2 (any offsets, f4/f8, endianness)."""
    by_name = {f.name: f for f in msg.fields}
    missing = [n for n in "xyz" if n not in by_name]
    if missing:
        raise ValueError(f"PointCloud2 has fields {sorted(by_name)}; x, y, z are needed "
                         f"(missing {missing})")
    order = ">" if msg.is_bigendian else "<"
    height, width, step = int(msg.height), int(msg.width), int(msg.point_step)
    raw = np.asarray(msg.data, dtype=np.uint8)
    if raw.size < height * int(msg.row_step) or int(msg.row_step) < width * step:
        raise ValueError(f"PointCloud2 holds {raw.size} bytes, {height} rows of row_step "
                         f"{msg.row_step} (width {width} x point_step {step}) are needed")
    rows = raw[:height * int(msg.row_step)].reshape(height, int(msg.row_step))
    points = np.ascontiguousarray(rows[:, :width * step]).reshape(height, width, step)
    out = np.empty((height, width, 3), dtype=np.float32)
    for i, name in enumerate("xyz"):
        f = by_name[name]
        if f.datatype not in (_FLOAT32, _FLOAT64):
            raise ValueError(f"PointCloud2 field {name!r} has datatype {f.datatype}; "
                             "float32 (7) or float64 (8) is expected")
        dt = np.dtype(order + ("f4" if f.datatype == _FLOAT32 else "f8"))
        block = np.ascontiguousarray(points[..., f.offset:f.offset + dt.itemsize])
        out[..., i] = block.view(dt)[..., 0]
    return out


def quat_wxyz(q: Any) -> np.ndarray:
    return np.array([q.w, q.x, q.y, q.z], dtype=np.float64)


def vec3(v: Any) -> np.ndarray:
    return np.array([v.x, v.y, v.z], dtype=np.float64)
