"""The data a deploy loop exchanges with a robot, as typed records (numpy, SI units).

These are transport-neutral: the in-process sim transport builds them from
MuJoCo, the UDP transport decodes them from the wire format of
:mod:`~sparsetrav.hardware.pm01.deploy.protocol`. ``J`` is the number of joints
in the robot's joint order (the PM-01's 24), quaternions are (w, x, y, z).
Stamps are integer nanoseconds of the *robot's* monotonic clock, so state and
lidar ages compare on one clock.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np


class CommandMode(enum.IntEnum):
    """What a joint command asks the robot to do (wire values are these ints)."""

    PD = 1
    """Track ``q_target`` with the PD gains ``kp``, ``kd`` of the command."""
    DAMPING = 2
    """kp = 0: pure joint damping ``tau = -kd qd`` (the safe state; the robot sags)."""


class RobotMode(enum.IntEnum):
    """What the robot reports it is doing (echoed in every state message)."""

    IDLE = 0
    """No command received yet: the robot's own controller holds it (stand or hang hold)."""
    TRACKING = 1
    """Applying the last PD command."""
    DAMPING = 2
    """Damping: commanded, or the robot's own watchdog fired (no command in time)."""


@dataclass
class RobotState:
    """One proprioceptive sample of the robot.

    Attributes:
        seq: sender's sequence number (increases by 1 per state message).
        stamp_ns: robot clock at the sample [ns].
        q: (J,) joint positions [rad]; qd: (J,) joint velocities [rad/s];
        tau: (J,) estimated joint torques [N·m].
        imu_quat: (4,) base orientation, odometry frame ← base.
        imu_gyro: (3,) base angular velocity in the base frame [rad/s].
        imu_acc: (3,) specific force in the base frame [m/s²].
        base_pos: (3,) base position in the odometry frame [m];
        base_quat: (4,) base orientation in the odometry frame.
        voltage: battery voltage [V]; current: battery current [A] (NaN: not measured).
        mode: the robot's :class:`RobotMode`.
        command_seq: sequence number of the last command the robot applied (0: none).
    """

    seq: int
    stamp_ns: int
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    imu_quat: np.ndarray
    imu_gyro: np.ndarray
    imu_acc: np.ndarray
    base_pos: np.ndarray
    base_quat: np.ndarray
    voltage: float
    current: float = float("nan")
    mode: RobotMode = RobotMode.IDLE
    command_seq: int = 0

    @property
    def num_joints(self) -> int:
        return int(self.q.shape[0])


@dataclass
class LidarScan:
    """One complete lidar frame as a driver delivers it (organized, sensor frame).

    Attributes:
        frame_id: increases by 1 per frame (a gap means a lost frame).
        stamp_ns: robot clock at capture [ns].
        points: (H, W, 3) float32 x, y, z [m] in the mounted sensor frame (x
            boresight, y left, z up), (azimuth, elevation) order; NaN = no return.
            H, W: the native 144 × 192 grid, or the decimated 36 × 48 one
            (see :class:`~sparsetrav.hardware.pm01.deploy.lidar_grid.LidarLayout`).
        sensor_pos: (3,) sensor position in the odometry/scene frame [m] (NaN: unknown).
        sensor_quat: (4,) sensor orientation, scene frame ← sensor (NaN: unknown).
    """

    frame_id: int
    stamp_ns: int
    points: np.ndarray
    sensor_pos: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    sensor_quat: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))


@dataclass
class JointCommand:
    """One command to the robot, all J joints in the robot's joint order.

    Attributes:
        seq: sequence number (increases by 1 per command).
        stamp_ns: deploy clock when the command was formed [ns].
        mode: :class:`CommandMode`.
        q_target: (J,) joint targets [rad] (inside the soft joint band).
        kp: (J,) stiffness [N·m/rad] (zeros in damping); kd: (J,) damping [N·m·s/rad].
        state_seq: sequence number of the state the command was computed from.
    """

    seq: int
    stamp_ns: int
    mode: CommandMode
    q_target: np.ndarray
    kp: np.ndarray
    kd: np.ndarray
    state_seq: int = 0


@dataclass(frozen=True)
class RobotInfo:
    """What a robot says about itself when a deploy connects (protocol INFO message).

    Attributes:
        robot: robot name (``pm01``).
        joint_names: the order of every J-vector it sends and expects.
        lidar_grid: ``native`` (144 × 192) or ``decimated`` (36 × 48) frames.
        state_rate_hz: how often it sends states; command_timeout_s: its watchdog.
        scene_mjcf: MJCF of the world, when the robot is a simulation ("" otherwise).
    """

    robot: str
    joint_names: tuple[str, ...]
    lidar_grid: str = "decimated"
    state_rate_hz: float = 200.0
    command_timeout_s: float = 0.1
    scene_mjcf: str = ""
