"""Cast E1R frames from logged sensor poses into a logged scene, through a lidar noise model.

What :class:`~sparsetrav.perception.lidar.raycast.LidarSensor` does for a robot's
``lidar`` site, done for poses read from a log: one backend env per frame (the
static scene copied), the noise model's rays (mounting rotation and offset
folded into the pose, as the sensor does), MuJoCo's batched ray cast, and the
noise model's range stage. Replays and the synthesizer share it, so the truth
and the baseline see the same geometry.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import torch
from scipy.spatial.transform import Rotation

from sparsetrav.core.sim.backend import SimConfig
from sparsetrav.core.sim.cpu import CpuBackend
from sparsetrav.perception.lidar.raycast import LidarConfig

WORLD_GROUP = 0  # the scene's static geometry; the robot's own geoms are not cast against


_PRIMITIVES = {int(t) for t in (mujoco.mjtGeom.mjGEOM_PLANE, mujoco.mjtGeom.mjGEOM_SPHERE,
                                 mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_ELLIPSOID,
                                 mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_BOX)}


def static_world(model: mujoco.MjModel) -> mujoco.MjModel:
    """The scene's static world geoms (body 0, group 0) alone, when all are primitives.

    A ray is tested against every geom of the model before the group filter, so a
    logged scene that also holds the robot (a stand log) casts several times slower
    than its world; meshes and height fields need their assets, so a world with them
    is kept whole.
    """
    ids = [g for g in range(model.ngeom)
           if model.geom_bodyid[g] == 0 and model.geom_group[g] == WORLD_GROUP]
    if not ids or any(int(model.geom_type[g]) not in _PRIMITIVES for g in ids):
        return model
    spec = mujoco.MjSpec()
    for g in ids:
        spec.worldbody.add_geom(type=mujoco.mjtGeom(int(model.geom_type[g])),
                                size=model.geom_size[g].copy(), pos=model.geom_pos[g].copy(),
                                quat=model.geom_quat[g].copy(), group=WORLD_GROUP)
    return spec.compile()


def quat_to_mat(quat_wxyz: np.ndarray) -> np.ndarray:
    """(F, 4) unit quaternions w x y z -> (F, 3, 3) rotations (world <- sensor)."""
    out = np.zeros((len(quat_wxyz), 9))
    for i, q in enumerate(np.asarray(quat_wxyz, dtype=np.float64)):
        mujoco.mju_quat2Mat(out[i], q / np.linalg.norm(q))
    return out.reshape(-1, 3, 3)


class FrameCaster:
    """Rays of F frames at once.

    Attributes:
        pos: (F, 3) sensor origins, world frame [m]. rot: (F, 3, 3) world <- sensor.
        directions: (A, E, 3) nominal unit directions, sensor frame.
    """

    def __init__(self, model: mujoco.MjModel, pos: np.ndarray, rot: np.ndarray,
                 directions: torch.Tensor, nthread: int = 1) -> None:
        if len(pos) != len(rot) or len(pos) == 0:
            raise ValueError(f"FrameCaster: {len(pos)} positions and {len(rot)} rotations; "
                             "give one pose per frame (at least one)")
        self.backend = CpuBackend(static_world(model), len(pos), SimConfig(nthread=nthread))
        self.backend.forward()
        self.pos = torch.as_tensor(pos, dtype=torch.float64)
        self.rot = torch.as_tensor(rot, dtype=torch.float64)
        self.directions = directions
        self.groups = tuple(int(g == WORLD_GROUP) for g in range(6))

    @property
    def num_frames(self) -> int:
        return len(self.pos)

    def cast(self, noise, pose: tuple[torch.Tensor, torch.Tensor] | None = None
             ) -> tuple[torch.Tensor, torch.Tensor]:
        """(dist (F, A, E, S) [m], inf = miss; geom (F, A, E, S)) for the noise model's rays,
        from the frames' poses or from ``pose`` ((F, 3) origins, (F, 3, 3) rotations)."""
        f = self.num_frames
        a, e = self.directions.shape[:2]
        ids = torch.arange(f)
        offset, mount, dirs = noise.rays(ids)
        pos, rot = (self.pos, self.rot) if pose is None else pose
        if offset is not None:
            pos = pos + torch.matmul(rot, offset[..., None])[..., 0]
        if mount is not None:
            rot = torch.matmul(rot, mount)
        samples = dirs.shape[2]
        world = torch.matmul(dirs.reshape(dirs.shape[0], -1, 3), rot.transpose(1, 2))
        dist, geom = self.backend.ray(pos[:, None, :], world.contiguous(), geomgroup=self.groups)
        dist = dist.to(torch.float64).reshape(f, a, e, samples)
        dist = dist.masked_fill(dist < 0, math.inf)
        return dist, geom.to(torch.long).reshape(f, a, e, samples)


def poses_at(t_log: np.ndarray, pos: np.ndarray, quat_wxyz: np.ndarray,
             t: np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
    """The logged pose track at times ``t``: (F, 3) origins, (F, 3, 3) world <- sensor.

    Piecewise linear in position and along the relative rotation between successive
    logged poses (constant rate), continued linearly past the first and last pose. At
    10 Hz the walks here (periods of 2.3 s and more) are off the chord by under 0.5 mm
    and 0.02 deg, below the logged pose's own noise (1 mm, 1 mrad).
    """
    if len(t_log) < 2:
        raise ValueError("poses_at: the log has fewer than 2 /lidar/pose messages; a "
                         "frame latency needs the pose track around each frame")
    k = np.clip(np.searchsorted(t_log, t) - 1, 0, len(t_log) - 2)
    s = (t - t_log[k]) / (t_log[k + 1] - t_log[k])
    p = pos[k] + s[:, None] * (pos[k + 1] - pos[k])
    rot = Rotation.from_quat(np.asarray(quat_wxyz)[:, [1, 2, 3, 0]])  # scipy: x y z w
    step = (rot[k].inv() * rot[k + 1]).as_rotvec()
    r = rot[k] * Rotation.from_rotvec(s[:, None] * step)
    return (torch.as_tensor(p, dtype=torch.float64),
            torch.as_tensor(r.as_matrix(), dtype=torch.float64))


def gate(r: torch.Tensor, range_gate: tuple[float, float]) -> torch.Tensor:
    """Ranges outside the gate (and misses) to inf, as the sensor's -1 sentinel means."""
    low, high = range_gate
    return r.masked_fill(~((r >= low) & (r <= high)), math.inf)


def replay_config(cfg: LidarConfig) -> LidarConfig:
    """``cfg`` with the per-episode calibration draws off, for replays and the synthetic truth.

    A real sensor's mounting error is one fixed value (``lidar_mount_miscalibration``),
    not a draw: with the draws on, every frame of a log (one env per frame) got its
    own rotation of up to 5 deg and offset of up to 2 cm.
    """
    return dataclasses.replace(cfg, noise=dataclasses.replace(
        cfg.noise, calib_rotation=0.0, calib_position=0.0))
