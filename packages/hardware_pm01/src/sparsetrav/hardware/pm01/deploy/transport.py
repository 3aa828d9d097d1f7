"""The one interface every deploy transport implements, and the in-process sim transport.

A transport connects the control loop to a robot::

    info = transport.connect(timeout_s)     # handshake: the robot's joint order, lidar grid
    state, scan = transport.poll()          # newest state / complete lidar frame since the
                                            # last poll (None: nothing new)
    transport.send(command)                 # one JointCommand, or None: nothing to send
                                            # this tick (before the first start)
    transport.close()

``stats()`` returns counters (messages received, lost by sequence gaps, ...).
Registered through ``register_hardware`` as ``sim`` (this module) and ``udp``
(:mod:`~sparsetrav.hardware.pm01.deploy.udp`).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from sparsetrav.hardware.pm01.deploy.messages import (
    JointCommand,
    LidarScan,
    RobotInfo,
    RobotState,
)
from sparsetrav.hardware.pm01.deploy.sim_robot import SimRobot, SimRobotConfig


@runtime_checkable
class Transport(Protocol):
    name: str

    def connect(self, timeout_s: float = 10.0) -> RobotInfo: ...

    def poll(self) -> tuple[RobotState | None, LidarScan | None]: ...

    def send(self, command: JointCommand | None) -> None: ...

    def close(self) -> None: ...

    def stats(self) -> dict[str, int]: ...


class SimTransport:
    """The MuJoCo PM-01 in this process, in lock step with the loop.

    ``send`` applies the command (None: the robot keeps doing what it does) and
    advances the world one control period (``substeps`` physics steps, lidar
    frames captured on the 10 Hz sim clock); ``poll`` returns the state reached.
    Physics thus runs after the command is formed, outside the loop's
    state-to-command time. No sockets, no sleeping: with a
    :class:`~sparsetrav.hardware.pm01.deploy.clock.VirtualClock` a run is
    deterministic and as fast as the CPU allows; with a real clock it paces at
    real time.
    """

    name = "sim"

    def __init__(self, robot: SimRobot, substeps: int = 4) -> None:
        self.robot = robot
        self.substeps = substeps
        self.sent = 0
        self.polled = 0

    @classmethod
    def from_config(cls, config: SimRobotConfig | None = None) -> SimTransport:
        config = config or SimRobotConfig()
        robot = SimRobot(config)
        return cls(robot, substeps=robot.control_substeps)

    def connect(self, timeout_s: float = 10.0) -> RobotInfo:
        return self.robot.info(state_rate_hz=1.0 / (self.robot.dt * self.substeps))

    def poll(self) -> tuple[RobotState | None, LidarScan | None]:
        self.polled += 1
        return self.robot.state(), self.robot.take_scan()

    def send(self, command: JointCommand | None) -> None:
        if command is not None:
            self.sent += 1
            self.robot.apply(command)
        for _ in range(self.substeps):
            self.robot.step()

    def close(self) -> None:
        pass

    def stats(self) -> dict[str, int]:
        return {"commands_sent": self.sent, "states_received": self.polled, "states_lost": 0}
