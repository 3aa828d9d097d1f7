"""Fuzzed robot data (NaN, Inf, huge values, wrong shapes) never yields a non-finite or
out-of-limit joint command, and never crashes the loop."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from sparsetrav.core.policy import load_policy
from sparsetrav.hardware.pm01.deploy.messages import CommandMode, LidarScan, RobotInfo
from sparsetrav.hardware.pm01.deploy.runtime import DeployRuntime, RuntimeConfig
from sparsetrav.hardware.pm01.deploy.supervisor import SupervisorConfig

FIELDS = {"q": 24, "qd": 24, "tau": 24, "imu_quat": 4, "imu_gyro": 3, "base_pos": 3,
          "base_quat": 4}
wild = st.floats(allow_nan=True, allow_infinity=True, width=64)
tame = st.floats(-1e3, 1e3, width=64)  # finite: these reach the policy


def _array(n: int):
    shapes = st.sampled_from([(n,), (n,), (n,), (n - 1,), (n + 2,), (), (n, 2)])
    return shapes.flatmap(lambda s: hnp.arrays(np.float64, s, elements=st.one_of(wild, tame)))


@st.composite
def corrupted_state(draw, base):
    changes = {}
    for name in draw(st.sets(st.sampled_from(sorted(FIELDS)), max_size=3)):
        changes[name] = draw(_array(FIELDS[name]))
    if draw(st.booleans()):
        changes["voltage"] = draw(st.one_of(wild, tame))
    return dataclasses.replace(base, **changes)


@st.composite
def lidar_frame(draw):
    shape = draw(st.sampled_from([(36, 48, 3), (36, 48, 3), (144, 192, 3), (36, 35, 4), (5,)]))
    fill = draw(st.one_of(wild, tame))
    with np.errstate(over="ignore"):  # float64 -> float32 overflow is part of the fuzz
        points = np.full(shape, fill, dtype=np.float32)
    if len(shape) == 3 and draw(st.booleans()):  # a few nodes set to another value
        idx = draw(st.lists(st.tuples(st.integers(0, shape[0] - 1),
                                      st.integers(0, shape[1] - 1)), max_size=5))
        for a, e in idx:
            points[a, e] = draw(st.floats(-2.0, 2.0, width=32))
    return LidarScan(draw(st.integers(0, 2**31)), 0, points)


class ScriptedTransport:
    name = "scripted"

    def __init__(self, names) -> None:
        self.names, self.next, self.sent, self.seq = names, (None, None), [], 0

    def connect(self, timeout_s: float = 10.0):
        return RobotInfo("pm01", self.names)

    def poll(self):
        state, scan = self.next
        self.seq += 1  # every poll delivers a new state
        return (None if state is None else dataclasses.replace(state, seq=self.seq)), scan

    def send(self, command) -> None:
        if command is not None:
            self.sent.append(command)

    def close(self) -> None:
        pass

    def stats(self):
        return {}


@pytest.fixture(scope="module")
def fuzz_setup(exported, robot, sim_robot):
    sim_robot.reset()
    base = sim_robot.state()
    transport = ScriptedTransport(robot.joint_names)
    runtime = DeployRuntime(load_policy(exported), robot, transport,
                            RuntimeConfig(realtime=False,
                                          supervisor=SupervisorConfig(deadline_s=10.0)))
    runtime.connect()
    return runtime, transport, base


def _check(command, robot, meta) -> None:
    for name in ("q_target", "kp", "kd"):
        value = getattr(command, name)
        assert value.shape == (24,) and np.isfinite(value).all(), (name, value)
    assert np.all(command.q_target >= robot.soft_lower)
    assert np.all(command.q_target <= robot.soft_upper)
    if command.mode == CommandMode.PD:
        np.testing.assert_array_equal(command.kp, meta.kp)
    else:
        assert np.all(command.kp == 0) and np.all(command.kd >= 0)


@settings(max_examples=120, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_fuzzed_states_and_frames_never_give_bad_commands(fuzz_setup, robot, data):
    runtime, transport, base = fuzz_setup
    runtime.operator.put("start")  # a fresh run whenever the checks allow one
    for _ in range(data.draw(st.integers(1, 4), label="ticks")):
        state = data.draw(corrupted_state(base), label="state")
        scan = data.draw(st.one_of(st.none(), lidar_frame()), label="scan")
        transport.next = (state, scan)
        record = runtime.tick()
        runtime.clock.wait()
        if record.command is not None:
            _check(record.command, robot, runtime.meta)


def test_extreme_but_valid_state_reaches_the_policy_and_stays_in_band(fuzz_setup, robot):
    """Joints at their stops, 900 rad/s velocities, a goal 900 m away: the policy runs
    (no check fails) and its targets are still clipped into the soft band."""
    runtime, transport, base = fuzz_setup
    q = np.where(np.arange(24) % 2, robot.pos_upper, robot.pos_lower)
    state = dataclasses.replace(base, q=q, qd=np.full(24, 900.0))
    runtime.builder.set_goal((900.0, -900.0))
    transport.next = (state, None)
    runtime.operator.put("start")
    record = runtime.tick()
    assert record.running and record.command.mode == CommandMode.PD, runtime.supervisor.reason
    _check(record.command, robot, runtime.meta)
    runtime.builder.set_goal((0.0, 0.0))
