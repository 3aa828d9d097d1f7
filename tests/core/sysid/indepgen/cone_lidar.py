"""A cone lidar written from the E1R facts: 16 rays a pixel, inverse-square fusion, a moving sensor.

Grid (E1R datasheet and driver: 120 x 90 deg at 0.625 deg, 192 x 144 points,
10 Hz), as the log format stores it: rows along the 90 deg axis (azimuth about
the sensor's z), columns along the 120 deg axis (elevation), node k of n at
``(k - (n - 1) / 2) * 0.625 deg``, decimated by 4 to nodes 2, 6, 10, ... (36 x 48);
direction ``(cos el cos az, cos el sin az, sin el)`` in the sensor frame
(x boresight, y left, z up). A pixel's return: 16 rays spread over its beam
cone on a sunflower (golden-angle) pattern turned by a random angle every
frame, fused as ``Σ r⁻² r / Σ r⁻²`` over the rays that hit; then Gaussian
range noise, the driver's 5 mm range resolution and the sensor's range window.
The scene is static world geometry (bars, a wall, boxes) in front of the stand.

Truth departures (:class:`LidarTruth`): range bias, a frame latency (the frame
is taken ``latency_s`` before its stamp while the logged pose is the stamp's),
a mounting error (rotation and translation in the sensor frame) and the cone's
half-angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import mujoco
import numpy as np

SPACING = math.radians(0.625)
NATIVE = (144, 192)  # azimuth (90 deg axis), elevation (120 deg axis)
DECIMATION = 4
RAYS = 16
RANGE_SIGMA = 0.01
RANGE_STEP = 0.005  # driver distance resolution
WINDOW = (0.1, 30.0)  # blind zone, maximum range


@dataclass
class LidarTruth:
    range_bias: float = 0.0
    latency_s: float = 0.0
    mount_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mount_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    cone_half_angle: float = SPACING / 2


def directions() -> np.ndarray:
    """(36, 48, 3) unit directions of the decimated grid, sensor frame."""
    def nodes(n: int) -> np.ndarray:
        k = np.arange(n)[DECIMATION // 2::DECIMATION]
        return (k - (n - 1) / 2) * SPACING
    az, el = np.meshgrid(nodes(NATIVE[0]), nodes(NATIVE[1]), indexing="ij")
    return np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=-1)


def _cone(d: np.ndarray, half: float, turn: float) -> np.ndarray:
    """(P, RAYS, 3): directions in the cone of half-angle ``half`` about each of ``d`` (P, 3)."""
    i = np.arange(RAYS) + 0.5
    rho = np.sqrt(i / RAYS)  # equal area per ray on the cone's disk
    phi = i * math.pi * (3 - math.sqrt(5)) + turn
    u = np.cross(d, [0.0, 0.0, 1.0])
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(d, u)
    tan = math.tan(half) * rho
    out = (d[:, None] + tan[None, :, None] * (np.cos(phi)[None, :, None] * u[:, None]
                                              + np.sin(phi)[None, :, None] * v[:, None]))
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), \
        math.cos(y), math.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _quat_mat(wxyz: np.ndarray) -> np.ndarray:
    w, x, y, z = wxyz / np.linalg.norm(wxyz)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _yaw_pitch_quat(yaw: float, pitch_up: float) -> np.ndarray:
    # yaw about z, then a rotation about y by -pitch_up (positive looks up)
    qy = np.array([math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)])
    qp = np.array([math.cos(-pitch_up / 2), 0, math.sin(-pitch_up / 2), 0])
    return _mul(qy, qp)


class ConeLidar:
    """The lidar of :func:`.generate.generate`: scene, declared baseline, frames and poses.

    ``x0`` is the middle of the walk (m in front of the stand); the sensor moves
    along x at up to ``speed`` m/s.
    """

    def __init__(self, x0: float = 5.0, speed: float = 0.45, height: float = 1.3,
                 pose_noise: tuple[float, float] = (1e-3, 1e-3)) -> None:
        self.x0, self.speed, self.height, self.pose_noise = x0, speed, height, pose_noise
        noise = {"range_sigma": RANGE_SIGMA, "edge_drop_prob": 0.0, "edge_mix_prob": 0.0,
                 "outlier_prob": 0.0, "freeze_prob": 0.0, "calib_rotation": 0.0,
                 "calib_position": 0.0}
        self.config = {"lidar": {"model": "training", "noise": noise,
                                 "scan": {"range_gate": list(WINDOW)}}}

    def _geoms(self) -> list[dict]:
        x = self.x0
        box, cap = mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_CAPSULE
        out = [dict(type=box, pos=[x + 2.6, 0.0, 1.2], size=[0.05, 2.0, 1.2]),  # wall
               dict(type=box, pos=[x + 1.0, -0.9, 0.4], size=[0.2, 0.2, 0.4]),
               dict(type=box, pos=[x + 0.3, 0.8, 0.25], size=[0.3, 0.15, 0.25]),
               dict(type=box, pos=[x, 0.0, 2.6], size=[2.0, 1.0, 0.02])]  # ceiling slab
        for k in range(7):
            xb = x - 1.2 + 0.4 * k
            out.append(dict(type=cap, fromto=[xb, -0.6, 1.9 + 0.05 * (k % 3), xb, 0.6,
                                              1.9 + 0.05 * (k % 3)], size=[0.025, 0, 0]))
        return out

    def add_scene(self, spec: mujoco.MjSpec) -> None:
        for k, g in enumerate(self._geoms()):
            spec.worldbody.add_geom(name=f"indep_scene/{k}", group=0, **g)

    def _world(self) -> tuple[mujoco.MjModel, mujoco.MjData]:
        spec = mujoco.MjSpec()
        for g in self._geoms():
            spec.worldbody.add_geom(**g)
        model = spec.compile()
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        return model, data

    def pose(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(F, 3) positions and (F, 4) w x y z of the sensor at times ``t``."""
        period = 14.0
        amp = self.speed * period / (2 * math.pi)
        pos = np.stack([self.x0 - 0.3 + amp * np.sin(2 * math.pi * t / period),
                        0.08 * np.sin(2 * math.pi * t / 9.0),
                        self.height + 0.04 * np.sin(2 * math.pi * t / 2.3)], axis=1)
        quat = np.stack([_yaw_pitch_quat(math.radians(8) * math.sin(2 * math.pi * s / 6.0),
                                         math.radians(25) + math.radians(4)
                                         * math.sin(2 * math.pi * s / 3.7)) for s in t])
        return pos, quat

    def frame(self, model, data, pos, rot, half: float, bias: float,
              rng: np.random.Generator) -> np.ndarray:
        """(36, 48, 3) float32 points, sensor frame, NaN = none, for a sensor at pos/rot."""
        d = directions().reshape(-1, 3)
        rays = _cone(d, half, rng.uniform(0, 2 * math.pi)).reshape(-1, 3)
        world = rays @ rot.T
        dist = np.zeros(len(world))
        geom = np.zeros(len(world), dtype=np.int32)
        mujoco.mj_multiRay(model, data, pos, world.reshape(-1).copy(), None, 1, -1, geom, dist,
                           None, len(world), 1e3)
        dist = dist.reshape(len(d), RAYS)
        hit = dist >= 0
        w = np.where(hit, 1.0 / np.maximum(dist, 1e-6) ** 2, 0.0)
        with np.errstate(invalid="ignore", divide="ignore"):
            r = (w * np.where(hit, dist, 0.0)).sum(1) / w.sum(1)
        r = r + bias + RANGE_SIGMA * rng.standard_normal(r.shape)
        r = np.round(r / RANGE_STEP) * RANGE_STEP
        ok = hit.any(1) & (r >= WINDOW[0]) & (r <= WINDOW[1])
        xyz = (d * r[:, None]).astype(np.float32)
        xyz[~ok] = np.nan
        return xyz.reshape(36, 48, 3)

    def write(self, bag, model, t0_ns: int, duration_s: float, truth: dict, seed: int) -> None:
        known = {f.name for f in fields(LidarTruth)}
        if set(truth) - known:
            raise ValueError(f"unknown lidar truth {sorted(set(truth) - known)}; use {known}")
        tr = LidarTruth(**truth)
        rng = np.random.default_rng(seed + 101)
        world, data = self._world()
        t = np.arange(round(duration_s * 10)) * 0.1
        pos, quat = self.pose(t)
        seen_pos, seen_quat = self.pose(t - tr.latency_s)
        mount = _rpy(*tr.mount_rpy)
        for k in range(len(t)):
            rot = _quat_mat(seen_quat[k])
            origin = seen_pos[k] + rot @ np.asarray(tr.mount_xyz)
            xyz = self.frame(world, data, origin, rot @ mount, tr.cone_half_angle,
                             tr.range_bias, rng)
            ns = t0_ns + round(t[k] * 1e9)
            p = pos[k] + self.pose_noise[0] * rng.standard_normal(3)
            dq = np.r_[1.0, 0.5 * self.pose_noise[1] * rng.standard_normal(3)]
            q = _mul(quat[k], dq / np.linalg.norm(dq))
            bag.pose(ns, p, q)
            bag.cloud(ns, xyz)


def _mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])
