"""Synthetic lidar logs: a sensor carried under a ladder, the validation model as the truth.

The stand log of :func:`sparsetrav.core.sysid.synth.synthesize` (joint states,
commands, battery) gets a ladder scene added 6 m in front of the stand (bars,
rails, posts, a wall; static, group 0, out of the robot's reach) and 10 Hz
``/lidar/points`` + ``/lidar/pose`` of an E1R walked under it.

Truth (:class:`~.footprint.FootprintLidar`): every pixel's footprint is the
validation model's (16 stratified rays in the beam cone, inverse-square
fusion), followed by the training model's per-pixel stages at the baseline's
values with the hidden lidar effects applied (range noise and bias, edge drop
and mix, outliers, freezes, mounting error; a frame latency casts each frame
from the pose ``delay_s`` before its stamp); the validation model's own edge
ramp and spurious draws are off, as the training stages carry those artifacts.
The baseline the log declares (``lidar`` in ``/sparsetrav/config``) is the
training model, which the simulator runs with one dithered ray a pixel; the
replay casts the footprint for it (``channel``), as it would for a real
sensor's frames. Nuisances: pose noise (the state estimate), range
quantization, and the truth's own footprint draws (jittered afresh per frame).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np
import torch

from sparsetrav.core.config.schema import to_data
from sparsetrav.core.sysid.library import load_library
from sparsetrav.core.sysid.synth import SynthConfig, synthesize
from sparsetrav.perception.effects.footprint import FootprintLidar
from sparsetrav.perception.effects.replay import FrameCaster, gate, replay_config
from sparsetrav.perception.lidar.raycast import LidarConfig
from sparsetrav.perception.lidar.scan_pattern import ray_directions


@dataclass(frozen=True)
class LidarSynthConfig:
    """Attributes:
        ladder_x: x of the ladder's first bar [m] (the stand is at the origin).
        bar_height, bar_spacing, bars: the ladder's bars [m].
        sensor_height: mean sensor height [m]; pitch: mean upward pitch [rad].
        pose_noise_m, pose_noise_rad: std of the logged pose's error (state estimate).
        range_quant: range quantization of the logged points [m].
        baseline: the lidar config the log declares (its noise model is the baseline).
    """

    ladder_x: float = 6.0
    bar_height: float = 1.75
    bar_spacing: float = 0.35
    bars: int = 6
    sensor_height: float = 1.35
    pitch: float = math.radians(20.0)
    pose_noise_m: float = 1e-3
    pose_noise_rad: float = 1e-3
    range_quant: float = 1e-3
    baseline: LidarConfig = dataclasses.field(default_factory=LidarConfig)


def add_ladder(spec: mujoco.MjSpec, cfg: LidarSynthConfig) -> None:
    """Bars, rails, two posts and a wall (static world geoms, group 0)."""
    body = spec.worldbody
    x0, h = cfg.ladder_x, cfg.bar_height
    length = cfg.bar_spacing * (cfg.bars - 1)
    for k in range(cfg.bars):
        x = x0 + k * cfg.bar_spacing
        body.add_geom(name=f"sysid_ladder/bar{k}", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                      fromto=[x, -0.4, h, x, 0.4, h], size=[0.02, 0, 0], group=0)
    for side in (-1, 1):
        body.add_geom(name=f"sysid_ladder/rail{side}", type=mujoco.mjtGeom.mjGEOM_BOX,
                      pos=[x0 + 0.5 * length, 0.42 * side, h], size=[0.5 * length, 0.02, 0.03])
        body.add_geom(name=f"sysid_ladder/post{side}", type=mujoco.mjtGeom.mjGEOM_BOX,
                      pos=[x0 + 0.9, 0.3 * side, 0.5], size=[0.12, 0.08, 0.5])
    body.add_geom(name="sysid_ladder/wall", type=mujoco.mjtGeom.mjGEOM_BOX,
                  pos=[x0 + length + 0.6, 0.0, 1.25], size=[0.05, 1.5, 1.25])


def sensor_path(t: np.ndarray, cfg: LidarSynthConfig) -> tuple[np.ndarray, np.ndarray]:
    """(F, 3) positions and (F, 4) w x y z orientations of a walk under the ladder."""
    x = cfg.ladder_x - 0.3 + 0.8 * (1 - np.cos(2 * np.pi * t / 20.0))
    pos = np.stack([x, 0.05 * np.sin(2 * np.pi * t / 7.0),
                    cfg.sensor_height + 0.03 * np.sin(2 * np.pi * t / 1.3)], axis=1)
    yaw = math.radians(6.0) * np.sin(2 * np.pi * t / 5.0)
    pitch = cfg.pitch + math.radians(3.0) * np.sin(2 * np.pi * t / 3.1)
    quat = np.zeros((len(t), 4))
    for i in range(len(t)):
        qy, qp = np.zeros(4), np.zeros(4)
        mujoco.mju_axisAngle2Quat(qy, [0, 0, 1], yaw[i])
        mujoco.mju_axisAngle2Quat(qp, [0, 1, 0], -pitch[i])  # -y pitch looks up
        mujoco.mju_mulQuat(quat[i], qy, qp)
    return pos, quat


class _LidarExtra:
    """The ``extra`` of :func:`synthesize`: scene geometry, config entry, frames."""

    def __init__(self, effects: Mapping[str, Mapping[str, float]], library, seed: int,
                 cfg: LidarSynthConfig) -> None:
        self.cfg, self.seed = cfg, seed
        truth, self.delay = cfg.baseline, 0.0
        for name, params in effects.items():
            values = library[name].check(params)
            truth = library[name].apply_lidar(truth, values)
            key = library[name].extra.get("frame_delay")
            if key is not None:  # lidar_latency: frames taken this long before their stamps
                self.delay += values[key]
        # No per-frame calibration draws (each frame is one env of the cast): the
        # truth's mounting error is the hidden effect's fixed one or none.
        self.truth = replay_config(truth)
        self.config = {"lidar": to_data(cfg.baseline)}

    def add_scene(self, spec: mujoco.MjSpec) -> None:
        add_ladder(spec, self.cfg)

    def write(self, writer, model, t0_ns: int, duration_s: float) -> None:
        cfg, rng = self.cfg, np.random.default_rng(self.seed + 7)
        scan = cfg.baseline.scan
        period = 1.0 / scan.refresh_rate
        t = np.arange(round(duration_s / period)) * period
        pos, quat = sensor_path(t, cfg)
        seen_pos, seen_quat = sensor_path(t - self.delay, cfg) if self.delay else (pos, quat)
        dirs = torch.as_tensor(ray_directions(scan), dtype=torch.float64)
        from sparsetrav.perception.effects.replay import quat_to_mat

        caster = FrameCaster(model, seen_pos, quat_to_mat(seen_quat), dirs)
        gen = torch.Generator().manual_seed(self.seed)
        truth = FootprintLidar(self.truth.noise, dirs, len(t), self.truth.range_gate, gen)
        dist, geom = caster.cast(truth)
        r, _ = truth.ranges(torch.arange(len(t)), dist, geom)
        r = gate(r, scan.range_gate)
        r = torch.round(r / cfg.range_quant) * cfg.range_quant if cfg.range_quant > 0 else r
        xyz = (dirs[None] * r[..., None]).numpy().astype(np.float32)
        xyz[~np.isfinite(r.numpy())] = np.nan
        frozen = truth.freeze(torch.arange(len(t))).numpy()
        frozen[0] = False
        for k in range(1, len(t)):
            if frozen[k]:
                xyz[k] = xyz[k - 1]  # the driver repeats its last frame
        for k in range(len(t)):
            stamp = t0_ns + round(t[k] * 1e9)
            p = pos[k] + cfg.pose_noise_m * rng.standard_normal(3)
            q = quat[k].copy()
            dq = np.r_[1.0, 0.5 * cfg.pose_noise_rad * rng.standard_normal(3)]
            mujoco.mju_mulQuat(q, quat[k].copy(), dq / np.linalg.norm(dq))
            writer.write_lidar_pose(stamp, p, q)
            writer.write_lidar(stamp, xyz[k])


def synthesize_with_lidar(out, effects: Mapping[str, Mapping[str, float]] | None = None,
                          seed: int = 0, cfg: SynthConfig | None = None,
                          lidar: LidarSynthConfig | None = None, registry=None, truth_hook=None):
    """:func:`synthesize` plus lidar frames; lidar effects go to the lidar truth."""
    from sparsetrav.core.plugins import get_registry

    registry = registry or get_registry()
    library = load_library(registry)
    effects = dict(effects or {})
    unknown = sorted(set(effects) - set(library))
    if unknown:
        raise ValueError(f"unknown effect(s) {unknown}; the library has {sorted(library)}")
    # Lidar effects are those with a lidar writer (no import of .library: it imports this
    # module lazily for its "synthesize" hook).
    on_lidar = {n: v for n, v in effects.items() if library[n].apply_lidar is not None}
    rest = {n: v for n, v in effects.items() if n not in on_lidar}
    extra = _LidarExtra(on_lidar, library, seed, lidar or LidarSynthConfig())
    return synthesize(out, rest, seed=seed, cfg=cfg, registry=registry, truth_hook=truth_hook,
                      extra=extra)
