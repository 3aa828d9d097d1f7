"""Log format: write with LogWriter, read back with read_log; bad input; crash safety."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from sparsetrav.core.logs import LogFormatError, LogWriter, read_log
from sparsetrav.core.logs.mcap_scan import scan_mcap

NAMES = ["j0", "j1", "j2"]


def _write(path, steps=20, lidar=True, topic_map=None, names=NAMES, flush=None):
    rng = np.random.default_rng(0)
    q = rng.normal(size=(steps, 3))
    with LogWriter(path, topic_map=topic_map, flush_interval_s=flush) as w:
        w.write_config(0, "robot: pm01\nkp: [1, 2]\n")
        w.write_scene(0, "<mujoco/>")
        for i in range(steps):
            ns = 1_000_000_000 + i * 20_000_000
            w.write_joint_state(ns, names, q[i], 2 * q[i], 3 * q[i])
            w.write_joint_command(ns, names[::-1], q[i][::-1] + 0.1)
            w.write_battery(ns, 50.0 - i * 0.01, 1.5)
            w.write_imu(ns, np.array([1.0, 0, 0, 0]), np.ones(3), np.array([0, 0, 9.81]))
            if lidar and i % 5 == 0:
                xyz = np.full((4, 6, 3), np.nan, np.float32)
                xyz[1, 2] = (1.0, 2.0, 3.0)
                w.write_lidar(ns, xyz)
                w.write_lidar_pose(ns, np.array([0.1, 0.2, 1.3]), np.array([0, 1.0, 0, 0]))
    return q


def test_roundtrip_arrays_and_shapes(tmp_path):
    q = _write(tmp_path / "bag")
    log = read_log(tmp_path / "bag")
    assert not log.truncated
    assert log.joint_names == tuple(NAMES)
    assert log.q.shape == (20, 3) and np.allclose(log.q, q)
    assert np.allclose(log.qd, 2 * q) and np.allclose(log.effort, 3 * q)
    # Commands were written in reverse joint order; the reader reorders them.
    assert np.allclose(log.cmd_q, q + 0.1)
    assert np.allclose(np.diff(log.t), 0.02) and log.t[0] == 0.0
    assert log.voltage.shape == (20,) and np.isclose(log.voltage[-1], 49.81, atol=1e-4)
    assert log.imu_quat.shape == (20, 4) and np.allclose(log.imu_accel[:, 2], 9.81)
    assert log.lidar_xyz.shape == (4, 4, 6, 3)
    assert np.allclose(log.lidar_xyz[0, 1, 2], (1, 2, 3))
    assert np.isnan(log.lidar_xyz[0, 0, 0]).all()
    assert np.allclose(log.pose_quat[0], (0, 1, 0, 0)) and np.allclose(log.lidar_t, [0, .1, .2, .3])
    assert log.config == {"robot": "pm01", "kp": [1, 2]} and log.scene_xml == "<mujoco/>"


def test_topic_map_and_joint_renames(tmp_path):
    tmap = {"topics": {"/joint_states": "/robot/js"}, "joints": {"a": "j0", "b": "j1", "c": "j2"}}
    _write(tmp_path / "bag", lidar=False, topic_map=tmap, names=["a", "b", "c"])
    with pytest.raises(LogFormatError, match=r"'/joint_states'.*missing.*topic-map"):
        read_log(tmp_path / "bag")
    log = read_log(tmp_path / "bag", topic_map=tmap, expected_joints=("j2", "j1", "j0"))
    assert log.joint_names == ("j2", "j1", "j0")
    yaml_map = tmp_path / "map.yaml"
    yaml_map.write_text("topics:\n  /joint_states: /robot/js\njoints: {a: j0, b: j1, c: j2}\n")
    assert read_log(tmp_path / "bag", topic_map=yaml_map).q.shape == (20, 3)


def test_unmatched_joints_named(tmp_path):
    _write(tmp_path / "bag", lidar=False)
    with pytest.raises(LogFormatError, match=r"missing \['J9'\].*not in the robot \['j2'\]"):
        read_log(tmp_path / "bag", expected_joints=("j0", "j1", "J9"))


def test_missing_path_and_unknown_map_key(tmp_path):
    with pytest.raises(LogFormatError, match="no such file"):
        read_log(tmp_path / "nope")
    with pytest.raises(LogFormatError, match="unknown canonical topic"):
        read_log(tmp_path / "nope", topic_map={"topics": {"/jointstates": "/x"}})


def test_empty_bag(tmp_path):
    LogWriter(tmp_path / "bag").close()
    with pytest.raises(LogFormatError, match="holds no messages"):
        read_log(tmp_path / "bag")


def test_truncated_file_reads_up_to_last_flush(tmp_path):
    """A torn tail (half a chunk) is dropped; the flushed chunks before it are read."""
    path = tmp_path / "bag"
    with LogWriter(path, flush_interval_s=None, compression="none") as w:
        for i in range(30):
            w.write_joint_state(i * 20_000_000 + 1, NAMES, np.full(3, i), np.zeros(3), np.zeros(3))
            w.write_joint_command(i * 20_000_000 + 1, NAMES, np.full(3, i))
            if i == 9:
                w.flush()
    mcap = path / "bag.mcap"
    data = mcap.read_bytes()
    (path / "metadata.yaml").unlink()
    # Cut inside the last chunk, the one written by close() after the flush at i = 9.
    scan = scan_mcap(mcap)
    assert scan.complete
    mcap.write_bytes(data[: len(data) // 2 + 200])
    log = read_log(path)
    assert log.truncated and log.q.shape == (10, 3) and log.q[-1, 0] == 9


def test_sigkill_leaves_readable_bag(tmp_path):
    """A recorder killed with SIGKILL: everything before its last flush reads back."""
    path = tmp_path / "bag"
    script = textwrap.dedent(f"""
        import numpy as np, os, sys, time
        from sparsetrav.core.logs import LogWriter
        w = LogWriter({str(path)!r}, flush_interval_s=None)
        for i in range(50):
            w.write_joint_state(i * 20_000_000 + 1, {NAMES!r}, np.full(3, i), np.zeros(3),
                                np.zeros(3))
            w.write_joint_command(i * 20_000_000 + 1, {NAMES!r}, np.zeros(3))
            if i == 39:
                w.flush()
        print("flushed", flush=True)
        time.sleep(60)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "flushed"
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    assert not (path / "metadata.yaml").exists()
    log = read_log(path)
    assert log.truncated and log.q.shape == (40, 3) and log.q[-1, 0] == 39


def test_wrong_message_type(tmp_path):
    _write(tmp_path / "bag", lidar=False)
    tmap = {"/battery": "/joint_states"}
    with pytest.raises(LogFormatError, match="carries sensor_msgs/msg/JointState"):
        read_log(tmp_path / "bag", topic_map=tmap)
