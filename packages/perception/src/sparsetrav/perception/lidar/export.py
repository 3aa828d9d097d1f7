"""Lidar frames to and from ``sensor_msgs/msg/PointCloud2`` (ROS 2 Humble, via rosbags), and PLY.

A frame here is one env's (A, E, 4) array (x, y, z, range; -1 = no return)
in the (azimuth, elevation) order of the scan pattern. Its cloud is
ORGANIZED: ``height = A`` rows, ``width = E`` columns, row-major, so a native
frame is the driver's 144 x 192 cloud (and a decimated one keeps its own
shape, e.g. 36 x 48). Fields x, y, z are float32 in the sensor frame; a node
without a return is NaN in all three (``is_dense = False``), the ROS
convention for organized clouds. The range is not stored: it is the norm of
(x, y, z), recomputed on reading.

Reading accepts any little- or big-endian cloud whose x, y, z fields are
float32 or float64, at any offsets and point step (a real driver's cloud
carries intensity and timestamps too), so recorded logs come back as frames.
"""

from __future__ import annotations

import pathlib
from typing import Any

import numpy as np

from sparsetrav.core.logs.messages import pointcloud, pointcloud_xyz, typestore
from sparsetrav.core.logs.topics import LIDAR_POINTS, TOPIC_TYPES

# The codec is the log's (core.logs.messages); typestore is re-exported from there.
__all__ = ["CLOUD_TYPE", "DEFAULT_FRAME_ID", "deserialize", "frame_to_pointcloud2",
           "pointcloud2_to_frame", "serialize", "typestore", "valid_points", "write_ply"]

CLOUD_TYPE = TOPIC_TYPES[LIDAR_POINTS]
DEFAULT_FRAME_ID = "e1r"


def _frame_array(frame: Any) -> np.ndarray:
    array = frame.detach().cpu().numpy() if hasattr(frame, "detach") else np.asarray(frame)
    if array.ndim != 3 or array.shape[-1] != 4:
        raise ValueError(f"frame of shape {array.shape}: expected one env's (A, E, 4) "
                         "(x, y, z, range) array; index the env first, e.g. frame.data[0]")
    return array


def frame_to_pointcloud2(frame: Any, stamp_ns: int = 0, frame_id: str = DEFAULT_FRAME_ID,
                         store: Any = None) -> Any:
    """An organized PointCloud2 (A rows x E columns, x y z float32, NaN = no return)."""
    array = _frame_array(frame)
    xyz = array[..., :3].astype(np.float32)
    xyz[array[..., 3] < 0] = np.nan  # -1 in every channel marks no return
    return pointcloud(stamp_ns, xyz, frame_id, store)


def pointcloud2_to_frame(msg: Any, range_gate: tuple[float, float] | None = None,
                         invalid_value: float = -1.0) -> np.ndarray:
    """An (height, width, 4) float32 frame from a PointCloud2; NaN points become invalid.

    ``range_gate`` (low, high) [m] also marks returns outside it invalid (a real
    log holds the driver's whole window, not the policy's gate).
    """
    # Field lookup, endianness and size checks are the log reader's (one decoder).
    xyz = pointcloud_xyz(msg)
    rng = np.linalg.norm(xyz, axis=-1)
    frame = np.concatenate([xyz, rng[..., None]], axis=-1).astype(np.float32)
    invalid = ~np.isfinite(xyz).all(axis=-1)
    if range_gate is not None:
        low, high = range_gate
        invalid |= ~((rng >= low) & (rng <= high))
    frame[invalid] = invalid_value
    return frame


def serialize(msg: Any, store: Any = None) -> bytes:
    """CDR bytes of a PointCloud2 (what a rosbag2 stores)."""
    store = store or typestore()
    return bytes(store.serialize_cdr(msg, CLOUD_TYPE))


def deserialize(raw: bytes, store: Any = None) -> Any:
    store = store or typestore()
    return store.deserialize_cdr(raw, CLOUD_TYPE)


def valid_points(frame: Any) -> np.ndarray:
    """(K, 3) x, y, z of the valid returns of an (A, E, 4) frame."""
    array = _frame_array(frame)
    return array[array[..., 3] >= 0][:, :3]


def write_ply(frame: Any, path: str | pathlib.Path) -> pathlib.Path:
    """The valid returns as a PLY point cloud (trimesh), sensor frame [m]."""
    import trimesh

    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    points = valid_points(frame).astype(np.float64)
    trimesh.PointCloud(points.reshape(-1, 3)).export(path)
    return path
