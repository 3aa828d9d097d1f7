"""Wire protocol v1: round trips, refusals of foreign or broken datagrams, lidar chunking,
sequence tracking."""

from __future__ import annotations

import numpy as np
import pytest

from sparsetrav.hardware.pm01.deploy import protocol as p
from sparsetrav.hardware.pm01.deploy.messages import (
    CommandMode,
    JointCommand,
    LidarScan,
    RobotInfo,
    RobotMode,
    RobotState,
)

J = 24
RNG = np.random.default_rng(0)


def _state(seq=7) -> RobotState:
    r = RNG.normal
    return RobotState(seq, 123_456_789, r(size=J), r(size=J), r(size=J), r(size=4), r(size=3),
                      r(size=3), r(size=3), r(size=4), 48.5, float("nan"), RobotMode.TRACKING,
                      42)


def test_state_and_command_round_trip_exactly():
    state = _state()
    got = p.unpack_state(*p.unpack(p.pack_state(state)))
    for name in ("q", "qd", "tau", "imu_quat", "imu_gyro", "imu_acc", "base_pos", "base_quat"):
        np.testing.assert_array_equal(getattr(got, name), getattr(state, name))
    assert (got.seq, got.stamp_ns, got.voltage, got.mode, got.command_seq) == (
        7, 123_456_789, 48.5, RobotMode.TRACKING, 42)
    assert np.isnan(got.current)
    cmd = JointCommand(9, 5, CommandMode.DAMPING, RNG.normal(size=J), np.zeros(J),
                       np.full(J, 3.0), state_seq=7)
    back = p.unpack_command(*p.unpack(p.pack_command(cmd)))
    assert (back.seq, back.stamp_ns, back.mode, back.state_seq) == (9, 5, CommandMode.DAMPING, 7)
    np.testing.assert_array_equal(back.q_target, cmd.q_target)
    np.testing.assert_array_equal(back.kd, cmd.kd)


def test_foreign_old_and_truncated_datagrams_are_refused_by_name():
    good = p.pack_state(_state())
    with pytest.raises(p.ProtocolError, match="magic"):
        p.unpack(b"XXXX" + good[4:])
    old = bytearray(good)
    old[4:6] = (2).to_bytes(2, "little")
    with pytest.raises(p.ProtocolError, match="protocol version 2"):
        p.unpack(bytes(old))
    with pytest.raises(p.ProtocolError, match="payload bytes"):
        p.unpack(good[:-8])
    header, payload = p.unpack(p.pack(p.MsgType.STATE, 1, 0, bytes(payload_of(good))[:-8]))
    with pytest.raises(p.ProtocolError, match="STATE for 24 joints"):
        p.unpack_state(header, payload)


def payload_of(datagram: bytes) -> memoryview:
    return p.unpack(datagram)[1]


def test_native_lidar_frame_is_chunked_and_reassembled_in_any_order():
    points = RNG.normal(size=(144, 192, 3)).astype(np.float32)
    points[5, 7] = np.nan
    scan = LidarScan(3, 999, points, np.array([1.0, 2.0, 3.0]), np.array([1.0, 0, 0, 0]))
    datagrams = p.pack_lidar(scan, first_seq=10)
    assert len(datagrams) > 1 and all(len(d) <= 65_507 for d in datagrams)
    asm = p.LidarAssembler()
    results = [asm.add(*p.unpack(d)) for d in reversed(datagrams)]
    assert all(r is None for r in results[:-1])
    got = results[-1]
    assert got.frame_id == 3 and got.stamp_ns == 999
    np.testing.assert_array_equal(got.points, points)
    np.testing.assert_array_equal(got.sensor_pos, [1.0, 2.0, 3.0])


def test_a_lost_chunk_drops_its_frame_but_not_the_next():
    asm = p.LidarAssembler()
    frame = lambda i: LidarScan(i, i, np.ones((144, 192, 3), np.float32))  # noqa: E731
    first = p.pack_lidar(frame(1), 1)
    for d in first[1:]:  # chunk 0 lost
        assert asm.add(*p.unpack(d)) is None
    second = p.pack_lidar(frame(2), 100)
    done = [asm.add(*p.unpack(d)) for d in second]
    assert done[-1].frame_id == 2 and asm.frames_dropped == 1
    assert asm.add(*p.unpack(first[0])) is None  # late chunk of an older frame: ignored


def test_decimated_frame_fits_one_datagram():
    scan = LidarScan(1, 0, np.zeros((36, 48, 3), np.float32))
    assert len(p.pack_lidar(scan, 1)) == 1


def test_sequence_tracker_counts_gaps_and_drops_repeats():
    seqs = p.SeqTracker()
    h = lambda s: p.Header(p.MsgType.STATE, s, 0)  # noqa: E731
    assert [seqs.accept(h(s)) for s in (1, 2, 5, 4, 5, 6)] == [True, True, True, False, False,
                                                               True]
    assert (seqs.lost, seqs.stale, seqs.received) == (2, 2, 4)
    assert seqs.accept(h(1))  is False  # a small step back is stale ...
    seqs.accept(h(5000))
    assert seqs.accept(h(3))  # ... a big one is a restarted sender


def test_info_json_round_trip_and_missing_fields():
    info = RobotInfo("pm01", ("a", "b"), "native", 200.0, 0.1, "<mujoco/>")
    body = p.unpack_json(payload_of(p.pack_json(p.MsgType.INFO, 1, 0, p.info_body(info))))
    assert p.parse_info(body) == info
    with pytest.raises(p.ProtocolError, match="joint_names"):
        p.parse_info({"robot": "pm01"})
