"""The ``lidar`` replay channel: logged poses in the logged scene through the baseline model.

Rows are frame statistics, each computed the same way on a measured frame and
on frames the candidate model produces from the same pose (Monte Carlo through
the simulator's own :class:`TrainingNoise`, common random numbers: every
candidate sees the same draws, so finite differences see the parameter, not
the dice). Pixel classes come from a clean cast at the logged pose: interior
(a return, no depth edge), edge (the training model's own edge test).

Kinds (the "joints" of the report), per analysed frame unless stated:
``range_bias`` and ``range_spread`` (mean and std of the per-pixel range
residual on interior pixels within ``CLOSE`` m), ``dropout`` (interior pixels
without a return), ``spurious`` (interior returns off by more than ``CLOSE``),
``edge_dropout``, ``edge_mixed`` (edge returns pulled farther by more than
``MIXED`` m), four ``geometry_*`` quadrant means of the clipped range residual
(what a mounting rotation moves), and ``frozen`` (share of repeated frames per
1 s window, over all frames). Each kind is divided by the noise floor of its
baseline residual (std of successive differences / sqrt 2), so rows are in units
of their own noise whatever the statistic: a kind the model gets wrong stands
out, one it gets right weighs as noise.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence

import numpy as np
import torch

from sparsetrav.core.logs import LogFormatError, RobotLog
from sparsetrav.core.sysid.channels import Channel
from sparsetrav.core.sysid.effect import Effect
from sparsetrav.perception.effects.replay import FrameCaster, gate, quat_to_mat
from sparsetrav.perception.lidar.grid_ops import max_neighbour_gap
from sparsetrav.perception.lidar.noise_base import CleanModel
from sparsetrav.perception.lidar.noise_training import TrainingNoise
from sparsetrav.perception.lidar.raycast import LidarConfig
from sparsetrav.perception.lidar.scan_pattern import E1RScanConfig, ray_directions

CLOSE = 0.1  # m: residuals beyond this are outliers, not range noise
MIXED = 0.05  # m: an edge return this much farther than the clean one is a mixed pixel
GEOMETRY_CLIP = 0.3  # m: clip of the quadrant residuals (a surface swap is not a distance)
REPLICAS = 1  # Monte-Carlo frames per analysed frame and candidate
FREEZE_DRAWS = 64  # freeze draws per frame (a Bernoulli rate needs many to be smooth)
MAX_FRAMES = 80  # analysed frames, evenly spread (the benchmark's 60 s log has 600)
FREEZE_WINDOW_S = 1.0
SEED = 12345  # the common random numbers
KINDS = ("range_bias", "range_spread", "dropout", "spurious", "edge_dropout", "edge_mixed",
         "geometry_low_right", "geometry_low_left", "geometry_high_right", "geometry_high_left",
         "frozen")


def _noise_floor(x: np.ndarray) -> float:
    floor = float(np.std(np.diff(x)) / np.sqrt(2)) if x.size > 2 else 0.0
    return max(floor, 1e-9)


def replay_config(cfg: LidarConfig) -> LidarConfig:
    """The baseline for a replay: per-episode calibration draws off (a real sensor's
    mounting error is one fixed value: ``lidar_mount_miscalibration``)."""
    return dataclasses.replace(cfg, noise=dataclasses.replace(
        cfg.noise, calib_rotation=0.0, calib_position=0.0))


def scan_for(shape: tuple[int, int]) -> E1RScanConfig:
    """The scan whose grid the logged frames have: the decimated 36 x 48 or native 144 x 192."""
    for scan in (E1RScanConfig(), E1RScanConfig(decimation=1)):
        if ray_directions(scan).shape[:2] == tuple(shape):
            return scan
    raise LogFormatError(f"/lidar/points frames are {shape[0]} x {shape[1]}; the E1R's "
                         "organized cloud is 144 x 192 (native) or 36 x 48 (decimated x4)")


class LidarChannel(Channel):
    """Residual rows (see the module docstring); ``row_names`` = :data:`KINDS`."""

    name, unit = "lidar", "noise floors"
    row_names = KINDS

    def __init__(self, log: RobotLog, scene_model, base: LidarConfig,
                 effects: Mapping[str, Effect]) -> None:
        self.effects = effects
        frames = np.asarray(log.lidar_xyz, dtype=np.float64)
        if frames.ndim != 4 or len(frames) < 8:
            raise LogFormatError(f"log {log.path}: {len(frames)} /lidar/points frames; the "
                                 "lidar channel needs at least 8 (10 Hz expected)")
        scan = scan_for(frames.shape[1:3])
        self.base = replay_config(dataclasses.replace(base, scan=scan))
        self.gate = scan.range_gate
        ranges = np.linalg.norm(frames, axis=-1)
        ranges[~np.isfinite(ranges)] = np.inf
        flat = np.nan_to_num(frames, nan=-7.0).reshape(len(frames), -1)
        self._frozen = np.r_[False, np.all(flat[1:] == flat[:-1], axis=1)]
        live = np.flatnonzero(~self._frozen)
        use = live[np.unique(np.linspace(0, len(live) - 1, min(MAX_FRAMES, len(live)))
                             .round().astype(int))]
        pos, quat = self._poses(log, log.lidar_t[use])
        self.directions = torch.as_tensor(ray_directions(scan), dtype=torch.float64)
        self.caster = FrameCaster(scene_model, pos, quat_to_mat(quat), self.directions)
        clean, _ = self.caster.cast(CleanModel(self.directions, len(use)))
        raw = clean[..., 0]
        self._r0 = gate(raw, self.gate)
        valid0 = torch.isfinite(self._r0)
        edge = max_neighbour_gap(raw) > self.base.noise.edge_threshold
        self._interior, self._edge = valid0 & ~edge, valid0 & edge
        a, e = raw.shape[1:]
        az = torch.arange(a)[:, None] >= a // 2
        el = torch.arange(e)[None, :] >= e // 2
        self._quad = [valid0 & (el == hi) & (az == left) for hi in (False, True)
                      for left in (False, True)]
        self._stat_meas = self._stats(torch.as_tensor(ranges[use]))
        self._freeze_windows = np.floor((log.lidar_t - log.lidar_t[0]) / FREEZE_WINDOW_S)
        self._freeze_meas = self._windowed(self._frozen.astype(float))
        n_win = len(self._freeze_meas)
        t_use, t_win = log.lidar_t[use], log.lidar_t[0] + FREEZE_WINDOW_S * np.arange(n_win)
        k = len(KINDS) - 1
        self.times = np.concatenate([np.repeat(t_use, k), t_win])
        self.joint = np.concatenate([np.tile(np.arange(k), len(use)), np.full(n_win, k)])
        self._num_frames_all = len(frames)
        self._casts: dict[tuple, torch.Tensor] = {}
        self._scale = np.ones(len(KINDS))
        base_res = self.residuals([{}])[0]
        self._scale = np.array([_noise_floor(base_res[self.joint == i])
                                for i in range(len(KINDS))])

    @staticmethod
    def _poses(log: RobotLog, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if log.pose_t.size == 0:
            raise LogFormatError(f"log {log.path}: /lidar/points without /lidar/pose; the "
                                 "replay needs the sensor pose in the scene frame per frame")
        idx = np.clip(np.searchsorted(log.pose_t, t), 0, log.pose_t.size - 1)
        prev = np.clip(idx - 1, 0, None)
        idx = np.where(np.abs(log.pose_t[prev] - t) < np.abs(log.pose_t[idx] - t), prev, idx)
        late = np.abs(log.pose_t[idx] - t).max()
        if late > 0.05:
            raise LogFormatError(f"log {log.path}: a /lidar/pose is {late:.3f} s from its "
                                 "frame; publish the pose with each frame (within 50 ms)")
        return log.pose_pos[idx], log.pose_quat[idx]

    def _windowed(self, x: np.ndarray) -> np.ndarray:
        w = self._freeze_windows.astype(int)
        return np.bincount(w, weights=x) / np.bincount(w)

    def _stats(self, r: torch.Tensor) -> np.ndarray:
        """(F', A, E) ranges (inf = none; F' a multiple of the analysed frames) -> (F, K-1)."""
        reps = r.shape[0] // self._r0.shape[0]
        rep = (lambda m: m.repeat(reps, 1, 1))  # noqa: E731
        r0, interior, edge = rep(self._r0), rep(self._interior), rep(self._edge)
        valid = torch.isfinite(r)
        d = torch.where(valid & torch.isfinite(r0), r - r0, torch.zeros_like(r))
        close = valid & interior & (d.abs() < CLOSE)
        n = close.sum((1, 2)).clamp(min=1)
        bias = (d * close).sum((1, 2)) / n
        spread = torch.sqrt((((d - bias[:, None, None]) ** 2) * close).sum((1, 2)) / n)
        n_int, n_edge = interior.sum((1, 2)).clamp(min=1), edge.sum((1, 2)).clamp(min=1)
        cols = [bias, spread, (~valid & interior).sum((1, 2)) / n_int,
                (valid & interior & (d.abs() >= CLOSE)).sum((1, 2)) / n_int,
                (~valid & edge).sum((1, 2)) / n_edge,
                (valid & edge & (d > MIXED)).sum((1, 2)) / n_edge]
        clipped = d.clamp(-GEOMETRY_CLIP, GEOMETRY_CLIP)
        for q in self._quad:
            m = rep(q) & valid
            cols.append((clipped * m).sum((1, 2)) / m.sum((1, 2)).clamp(min=1))
        out = torch.stack(cols, dim=1).to(torch.float64).numpy()
        return out.reshape(reps, -1, out.shape[1]).mean(0)

    def config(self, values: Mapping[str, Mapping[str, float]]) -> LidarConfig:
        cfg = self.base
        for name, params in values.items():
            effect = self.effects[name]
            cfg = effect.apply_lidar(cfg, effect.check(params))
        return cfg

    def _cast(self, cfg: LidarConfig) -> torch.Tensor:
        key = (cfg.noise.cone_angle, cfg.noise.calib_fixed_rpy)
        if key not in self._casts:
            if len(self._casts) > 48:
                self._casts.clear()
            gen = torch.Generator().manual_seed(SEED)
            noise = TrainingNoise(cfg.noise, self.directions, self.caster.num_frames, self.gate,
                                  gen)
            self._casts[key] = self.caster.cast(noise)[0]
        return self._casts[key]

    def predict(self, cfg: LidarConfig) -> tuple[np.ndarray, np.ndarray]:
        """(stats (F, K-1), frozen share per window) of the model ``cfg``."""
        dist = self._cast(cfg).repeat(REPLICAS, 1, 1, 1)
        f = dist.shape[0]
        noise = TrainingNoise(cfg.noise, self.directions, f, self.gate,
                              torch.Generator().manual_seed(SEED + 1))
        r, _ = noise.ranges(torch.arange(f), dist, torch.zeros(dist.shape, dtype=torch.long))
        stats = self._stats(gate(r, self.gate))
        frozen = noise.freeze(torch.arange(self._num_frames_all * FREEZE_DRAWS))
        frozen = frozen.reshape(-1, FREEZE_DRAWS).to(torch.float64).mean(1).numpy()
        frozen[0] = 0.0  # the first frame has no predecessor to repeat
        return stats, self._windowed(frozen)

    def residuals(self, candidates: Sequence[Mapping]) -> np.ndarray:
        out = np.zeros((len(candidates), self.times.size))
        for i, values in enumerate(candidates):
            stats, frozen = self.predict(self.config(values))
            res = np.concatenate([(stats - self._stat_meas).reshape(-1),
                                  frozen - self._freeze_meas])
            out[i] = res / self._scale[self.joint]
        return out

