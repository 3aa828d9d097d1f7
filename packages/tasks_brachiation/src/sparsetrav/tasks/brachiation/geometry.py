"""Bar-relative geometry on batched tensors: closest points on bar axes, frames, contacts.

Shapes: N envs, P query points, M bar slots (padded; ``valid`` marks real bars).
Lengths in m, angles in rad, forces in N, all in the world frame unless named.
"""

from __future__ import annotations

import torch

from sparsetrav.core.env.base_rewards import CONTACT_THRESHOLD_N
from sparsetrav.core.env.proprio import projected_gravity, quat_rotate, quat_rotate_inverse
from sparsetrav.core.env.proprio import quat_yaw as yaw

# Re-exported for the ladder tasks: the base block's contact threshold, core's heading.
__all__ = ["CONTACT_THRESHOLD_N", "yaw"]


def uprightness(base_quat: torch.Tensor) -> torch.Tensor:
    """(N,) cosine of the base tilt: 1 upright, 0 lying, -1 upside down."""
    return -projected_gravity(base_quat)[:, 2]


def closest_on_bars(points: torch.Tensor, endpoints: torch.Tensor, valid: torch.Tensor
                    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Nearest point on any bar axis segment for each query point.

    Args:
        points: (N, P, 3) query points.
        endpoints: (N, M, 2, 3) bar axis ends.
        valid: (N, M) bool, which bar slots hold a bar.
    Returns:
        distance (N, P) to the nearest axis [m], closest point (N, P, 3), bar index (N, P).
    """
    a, b = endpoints[:, None, :, 0], endpoints[:, None, :, 1]  # (N, 1, M, 3)
    ab = b - a
    t = ((points[:, :, None] - a) * ab).sum(-1) / (ab * ab).sum(-1).clamp(min=1e-12)
    foot = a + t.clamp(0.0, 1.0)[..., None] * ab  # (N, P, M, 3)
    dist = torch.linalg.norm(points[:, :, None] - foot, dim=-1)
    dist = torch.where(valid[:, None], dist, torch.full_like(dist, torch.inf))
    # argmin + gather: ``min(dim=)`` with indices is ~1000x slower on CPU here (measured).
    index = dist.argmin(dim=2)
    best = torch.gather(dist, 2, index[..., None]).squeeze(2)
    closest = torch.gather(foot, 2, index[..., None, None].expand(-1, -1, 1, 3)).squeeze(2)
    return best, closest, index


def points_in_body(env, bodies: torch.Tensor, local: torch.Tensor) -> torch.Tensor:
    """(N, B, 3) world positions of body-frame offsets ``local`` (B, 3) on ``bodies`` (B,)."""
    pos, quat = env.backend.xpos[:, bodies], env.backend.xquat[:, bodies]
    return pos + quat_rotate(quat, local.to(pos.dtype).expand_as(pos))


def body_in_frame(env, point: torch.Tensor, body: int) -> torch.Tensor:
    """World points (N, 3) in the frame of ``body``."""
    rel = point - env.backend.xpos[:, body]
    return quat_rotate_inverse(env.backend.xquat[:, body], rel)


class ContactSensors:
    """The robot's hand and foot contact sensors (data [count, fx, fy, fz], world frame).

    The force is MuJoCo's ``netforce``: what the body exerts on what it touches,
    so a hook loading a bar reads fz < 0 (tested in hardware_pm01).
    """

    def __init__(self, env) -> None:
        sensors = env.robot.contact_sensors
        missing = [k for k in ("hand_l", "hand_r", "foot_l", "foot_r") if k not in sensors]
        if missing:
            raise ValueError(f"robot {env.robot.name!r} lacks contact sensors {missing}; the "
                             "ladder tasks need hand_l/hand_r/foot_l/foot_r")
        layout = env.backend.layout
        self._slices = {k: layout.sensor_slice(sensors[k]) for k in ("hand_l", "hand_r",
                                                                      "foot_l", "foot_r")}

    def force(self, env, limbs: tuple[str, ...]) -> torch.Tensor:
        """(N, L, 3) net contact force of each limb [N]."""
        data = env.backend.sensordata
        return torch.stack([data[:, self._slices[k]][:, 1:4] for k in limbs], dim=1)

    def hands(self, env) -> torch.Tensor:
        """(N, 2, 3) hook forces, left then right."""
        return self.force(env, ("hand_l", "hand_r"))

    def feet(self, env) -> torch.Tensor:
        """(N, 2, 3) foot forces, left then right."""
        return self.force(env, ("foot_l", "foot_r"))


def quat_mul(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Hamilton product a ⊗ b of quaternions (..., 4) (w, x, y, z)."""
    aw, ax, ay, az = a.unbind(-1)
    bw, bx, by, bz = b.unbind(-1)
    return torch.stack([aw * bw - ax * bx - ay * by - az * bz,
                        aw * bx + ax * bw + ay * bz - az * by,
                        aw * by - ax * bz + ay * bw + az * bx,
                        aw * bz + ax * by - ay * bx + az * bw], dim=-1)
