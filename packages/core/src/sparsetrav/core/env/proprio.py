"""Proprioceptive observations computed from the backend's state (the same on the robot).

One frame (paper, "Policy Architecture"): positions and velocities of the
actuated joints (the held head-yaw excluded), IMU angular velocity, projected
gravity, and the previous action. For the PM-01: 23 + 23 + 3 + 3 + 23 = 75.
The IMU sits on the floating base, so its gyro reads the base's body-frame
angular velocity (a free joint's qvel[3:6]); gravity is rotated into the base
frame from the base quaternion.
"""

from __future__ import annotations

import torch


def quat_rotate_inverse(quat: torch.Tensor, vec: torch.Tensor) -> torch.Tensor:
    """Rotate world vectors (N, 3) into the frames of unit quaternions (N, 4) (w, x, y, z)."""
    w, xyz = quat[:, :1], quat[:, 1:]
    t = 2.0 * torch.cross(xyz, vec, dim=1)
    return vec - w * t + torch.cross(xyz, t, dim=1)


def quat_rotate(quat: torch.Tensor, vec: torch.Tensor) -> torch.Tensor:
    """Rotate frame vectors (..., 3) into the world by unit quaternions (..., 4) (w, x, y, z)."""
    w, xyz = quat[..., :1], quat[..., 1:]
    t = 2.0 * torch.cross(xyz, vec, dim=-1)
    return vec + w * t + torch.cross(xyz, t, dim=-1)


def quat_yaw(quat: torch.Tensor) -> torch.Tensor:
    """(...,) heading [rad] of unit quaternions (..., 4) (w, x, y, z): the angle of the body
    x axis about world z."""
    w, x, y, z = quat.unbind(-1)
    return torch.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def to_yaw_frame(vec: torch.Tensor, yaw: torch.Tensor) -> torch.Tensor:
    """World vectors (N, ..., 2) or (N, ..., 3) in the frame turned by ``yaw`` (N,) [rad]
    about world z; a third component (z) passes through unchanged."""
    c = torch.cos(yaw).view(-1, *([1] * (vec.dim() - 2)))
    s = torch.sin(yaw).view(-1, *([1] * (vec.dim() - 2)))
    x, y = vec[..., 0], vec[..., 1]
    return torch.stack([c * x + s * y, -s * x + c * y, *vec[..., 2:].unbind(-1)], dim=-1)


def projected_gravity(base_quat: torch.Tensor) -> torch.Tensor:
    down = torch.zeros(base_quat.shape[0], 3, dtype=base_quat.dtype)
    down[:, 2] = -1.0
    return quat_rotate_inverse(base_quat, down)


def proprio_frame(q_rel: torch.Tensor, qd: torch.Tensor, base_quat: torch.Tensor,
                  base_ang_vel_body: torch.Tensor, last_action: torch.Tensor) -> torch.Tensor:
    """(N, 3J' + 6) frame: joint pos (rel. default), joint vel, gyro, gravity, last action."""
    return torch.cat([q_rel, qd, base_ang_vel_body, projected_gravity(base_quat), last_action],
                     dim=1)
