"""The policy's inputs on the robot, built with the environment's own functions.

Proprio: :func:`sparsetrav.core.env.proprio.proprio_frame` (joint positions
relative to the default pose and velocities of the driven joints, gyro,
projected gravity, last action) stacked by
:class:`sparsetrav.core.env.history.FrameHistory`, exactly as
``SparsetravEnv._proprio`` / ``_observations`` do: at a (re)start the history
is filled with the current frame (last action 0) and the first observation
pushes that frame once more. Command:
:func:`sparsetrav.core.policy.observation.goal_command` from the operator's
goal (odometry frame) and the odometry base pose. Lidar:
:func:`~sparsetrav.hardware.pm01.deploy.lidar_grid.policy_grid`.

Projected gravity uses the IMU orientation (what the robot's IMU estimates),
the command the odometry pose; in simulation both are the base's pose.
"""

from __future__ import annotations

import numpy as np
import torch

from sparsetrav.core.env.history import FrameHistory
from sparsetrav.core.env.proprio import proprio_frame
from sparsetrav.core.policy import PolicyMetadata
from sparsetrav.core.policy.observation import goal_command
from sparsetrav.hardware.pm01.deploy.messages import RobotState


class ObservationBuilder:
    """Builds ``obs`` (1, D) and keeps the proprio history and last action of one robot.

    Attributes:
        last_action: (1, A) float64, the clipped raw action of the previous tick.
        goal_xy: (1, 2) float64 goal in the odometry frame [m]; trigger: (1,) bool.
    """

    def __init__(self, meta: PolicyMetadata) -> None:
        self.meta = meta
        names = list(meta.joint_names)
        self.action_ids = torch.tensor([names.index(n) for n in meta.action_joints])
        self.default = torch.tensor(meta.default_pos, dtype=torch.float64)[self.action_ids]
        a = meta.num_actions
        self.frame_dim = 3 * a + 6
        self.history = FrameHistory(1, self.frame_dim, int(meta.observation["history"]))
        self.command_layout = list(meta.observation["command"])
        self.last_action = torch.zeros(1, a, dtype=torch.float64)
        self.goal_xy = torch.zeros(1, 2, dtype=torch.float64)
        self.trigger = torch.zeros(1, dtype=torch.bool)

    @property
    def width(self) -> int:
        """D, the width of :meth:`observe`'s output."""
        return self.history.frames.shape[1] * self.frame_dim + len(self.command_layout)

    def frame(self, state: RobotState) -> torch.Tensor:
        """(1, 3A + 6) float32 proprio frame of ``state`` with the current last action."""
        q = torch.from_numpy(np.asarray(state.q, dtype=np.float64))[None]
        qd = torch.from_numpy(np.asarray(state.qd, dtype=np.float64))[None]
        quat = torch.from_numpy(np.asarray(state.imu_quat, dtype=np.float64))[None]
        gyro = torch.from_numpy(np.asarray(state.imu_gyro, dtype=np.float64))[None]
        q_rel = q[:, self.action_ids] - self.default
        return proprio_frame(q_rel, qd[:, self.action_ids], quat, gyro, self.last_action).float()

    def restart(self, state: RobotState) -> None:
        """A new episode: zero last action, history filled with the current frame."""
        self.last_action.zero_()
        self.history.reset(torch.tensor([0]), self.frame(state))

    def observe(self, state: RobotState) -> np.ndarray:
        """(1, D) float32 policy input (proprio history, then command) after pushing ``state``."""
        self.history.push(self.frame(state))
        pos = torch.from_numpy(np.asarray(state.base_pos, dtype=np.float64))[None]
        quat = torch.from_numpy(np.asarray(state.base_quat, dtype=np.float64))[None]
        cmd = goal_command(self.command_layout, self.goal_xy, pos, quat, self.trigger).float()
        return torch.cat([self.history.flat(), cmd], dim=1).numpy()

    def set_goal(self, goal_xy) -> None:
        """Goal (x, y) in the odometry frame [m]."""
        self.goal_xy[0, 0], self.goal_xy[0, 1] = (float(v) for v in goal_xy)

    def set_last_action(self, action: np.ndarray) -> None:
        """Remember the clipped action (A,) the policy just produced (the next frame's input)."""
        self.last_action[0] = torch.from_numpy(np.asarray(action, dtype=np.float64))
