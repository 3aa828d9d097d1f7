"""Deploy test fixtures: a tiny untrained student exported from the traverse env, the PM-01
deploy config, one shared simulated robot, and a transport that injects faults."""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import pytest

from sparsetrav.core.policy import load_policy
from sparsetrav.hardware.pm01.deploy.messages import RobotMode
from sparsetrav.hardware.pm01.deploy.robot_config import deploy_robot
from sparsetrav.hardware.pm01.deploy.runtime import DeployRuntime, RuntimeConfig
from sparsetrav.hardware.pm01.deploy.sim_robot import SimRobot, SimRobotConfig
from sparsetrav.hardware.pm01.deploy.supervisor import SupervisorConfig
from sparsetrav.hardware.pm01.deploy.transport import SimTransport


@pytest.fixture(scope="session")
def exported(tmp_path_factory):
    """Folder of an untrained student (ONNX + TorchScript + metadata) of the traverse task."""
    from sparsetrav.perception.export import export_untrained_student

    return export_untrained_student(tmp_path_factory.mktemp("student"))


@pytest.fixture(scope="session")
def robot():
    return deploy_robot("pm01")


@pytest.fixture(scope="session")
def sim_robot():
    """One hanging PM-01, reset by each user (building it settles the hang: ~3 s)."""
    return SimRobot(SimRobotConfig(scene="hanging"))


class FaultTransport:
    """Wraps a transport; ``fault`` names what to break in what :meth:`poll` returns."""

    def __init__(self, inner) -> None:
        self.inner, self.name = inner, "fault-" + inner.name
        self.fault: str | None = None

    def connect(self, timeout_s: float = 10.0):
        return self.inner.connect(timeout_s)

    def poll(self):
        state, scan = self.inner.poll()
        f = self.fault
        if f == "lost_communication":
            return None, None
        if f == "slow":
            time.sleep(0.04)
        if f == "stale_lidar":
            scan = None
        if state is not None:
            state = dataclasses.replace(state)
            if f == "nan_state":
                state.q = state.q.copy()
                state.q[5] = np.nan
            elif f == "inf_gyro":
                state.imu_gyro = np.array([0.0, np.inf, 0.0])
            elif f == "huge_velocity":
                state.qd = np.full_like(state.qd, 1e7)
            elif f == "joint_limit":
                state.q = state.q.copy()
                state.q[3] = 3.0  # left knee far past its 2.39 rad stop
            elif f == "low_battery":
                state.voltage = 29.0
            elif f == "robot_damping":
                state.mode = RobotMode.DAMPING
            elif f == "malformed_state":
                state.q = state.q[:-1]
        return state, scan

    def send(self, command) -> None:
        self.inner.send(command)

    def close(self) -> None:
        self.inner.close()

    def stats(self):
        return self.inner.stats()


@pytest.fixture
def make_runtime(exported, robot, sim_robot):
    """``make_runtime(fmt="onnx", supervisor=..., recorder=None)``: a lock-step runtime on the
    shared sim robot (reset), behind a :class:`FaultTransport`, already connected."""

    def make(fmt: str = "onnx", recorder=None, **supervisor) -> DeployRuntime:
        sim_robot.reset()
        transport = FaultTransport(SimTransport(sim_robot))
        sup = SupervisorConfig(**{"deadline_s": 1.0, **supervisor})
        runtime = DeployRuntime(load_policy(exported, fmt), robot, transport,
                                RuntimeConfig(supervisor=sup, realtime=False),
                                recorder=recorder)
        runtime.connect()
        return runtime

    return make
