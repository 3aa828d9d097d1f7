"""The ``lidar`` replay channel: logged poses in the logged scene through the baseline model.

Rows are frame statistics, each computed the same way on a measured frame and
predicted for the candidate model at the same pose. The prediction casts the
beam footprint (:class:`~.footprint.FootprintLidar`: 16 rays fused per pixel,
the same draws for every candidate) and takes the expected outcome of the
candidate's per-pixel range stages on it in closed form (:mod:`.expected`), so
finite differences see the parameter, not the dice. The footprint is cast at
the baseline's mounting, on a grid of beam cones and frame latencies
(:mod:`.casts`: a candidate's statistics interpolated between the nodes around
its cone and latency; a latency casts the frames from the logged pose track
``delay_s`` before their stamps). A candidate's other mounting rotation or
offset changes the statistics through the simulator's single-ray cast
(:class:`TrainingNoise`, 16 times cheaper; a mounting fit casts ~40 rotations):
its prediction is the footprint's plus the single-ray statistics' change from
the baseline mounting to its own (exact at the baseline mounting, first order
away from it). Without the footprint the fits of the edge effects took up the
single ray's missing one (edge bleed 12-18 % low, docs/sysid.md). Pixel
classes come from a clean cast at the logged pose: interior (an in-gate return,
no depth edge), edge (the training model's own edge test); only those pixels
are read.

Kinds (the "joints" of the report), per analysed frame unless stated:
``range_bias`` and ``range_spread`` (mean and std of the per-pixel range
residual on interior pixels within ``CLOSE`` m), ``dropout`` (interior pixels
without a return), ``spurious`` (interior returns off by more than ``CLOSE``),
``edge_dropout``, ``edge_mixed`` (edge returns pulled farther by more than
``MIXED`` m), ``geometry_roll`` / ``_pitch`` / ``_yaw`` (the frame's mounting
rotation by least squares on smooth interior pixels, see :meth:`LidarChannel._stats`),
and ``frozen`` (share of repeated frames per 1 s window, over all frames).
Each kind is divided by the noise floor of its baseline residual (std of
successive differences / sqrt 2; the frozen share's binomial spread) and
weighted as if it had one row per analysed frame, so rows are in units of their
own noise whatever the statistic: a kind the model gets wrong stands out, one
it gets right weighs as noise.
"""

from __future__ import annotations

import dataclasses
from collections import OrderedDict
from collections.abc import Mapping, Sequence

import numpy as np
import torch

from sparsetrav.core.logs import LogFormatError, RobotLog
from sparsetrav.core.sysid.channels import Channel
from sparsetrav.core.sysid.effect import Effect
from sparsetrav.perception.effects.casts import SEED, CandidateCasts
from sparsetrav.perception.effects.expected import (
    ExpectedStages,
    Moments,
    Thresholds,
    freeze_share,
    point_moments,
)
from sparsetrav.perception.effects.replay import FrameCaster, gate, quat_to_mat, replay_config
from sparsetrav.perception.lidar.grid_ops import max_neighbour_gap
from sparsetrav.perception.lidar.noise_base import CleanModel
from sparsetrav.perception.lidar.noise_training import NEUTRAL_TRAINING_NOISE, TrainingNoise
from sparsetrav.perception.lidar.raycast import LidarConfig
from sparsetrav.perception.lidar.scan_pattern import E1RScanConfig, ray_directions

CLOSE = 0.1  # m: residuals beyond this are outliers, not range noise
MIXED = 0.05  # m: an edge return this much farther than the clean one is a mixed pixel
SENS_STEP = 0.005  # rad: mounting rotation of the clean casts that give each pixel's slope
SMOOTH = 0.03  # m per SENS_STEP: a pixel whose range moves more is not on one surface
LINEAR_SPAN = 0.03  # rad: registration pixels stay linear out to this rotation (the draws')
SLOPE_TOLERANCE = 0.2  # share of the local slope the slope over +-LINEAR_SPAN may differ by
REGISTRATION_RIDGE = 1.0  # m^2/rad^2: keeps frames with few smooth pixels near zero rotation
MAX_FRAMES = 80  # analysed frames, evenly spread (the benchmark's 60 s log has 600)
FREEZE_WINDOW_S = 1.0
GAP_CACHE = 64  # single-ray statistics at the baseline geometry kept, per stage parameters
KINDS = ("range_bias", "range_spread", "dropout", "spurious", "edge_dropout", "edge_mixed",
         "geometry_roll", "geometry_pitch", "geometry_yaw",
         "frozen")
COUNT_KINDS = [2, 3, 4, 5]  # dropout, spurious, edge_dropout, edge_mixed: shares of pixels
# A count kind's floor is at most this many times its binomial spread under the baseline:
# on null logs the ratio is 0.6-1.6 (edge_mixed, the truth's fused silhouettes), on a
# mounting log 2.6-3.6 (the hidden rotation's own surface swaps).
FLOOR_CAP = 2.0


def _noise_floor(x: np.ndarray) -> float:
    floor = float(np.std(np.diff(x)) / np.sqrt(2)) if x.size > 2 else 0.0
    return max(floor, 1e-9)


def scan_for(shape: tuple[int, int], declared: E1RScanConfig | None = None) -> E1RScanConfig:
    """The declared scan (its range gate, rate, spacing) on the grid the logged frames have:
    its own, or the decimated 36 x 48 or native 144 x 192 when the frames are those."""
    declared = declared or E1RScanConfig()
    tries = [declared, *(dataclasses.replace(declared, decimation=d, keep_top_elevations=None)
                         for d in (4, 1))]
    for scan in tries:
        if ray_directions(scan).shape[:2] == tuple(shape):
            return scan
    raise LogFormatError(f"/lidar/points frames are {shape[0]} x {shape[1]}; the E1R's "
                         "organized cloud is 144 x 192 (native) or 36 x 48 (decimated x4)")


class LidarChannel(Channel):
    """Residual rows (see the module docstring); ``row_names`` = :data:`KINDS`."""

    name, unit = "lidar", "noise floors"
    row_names = KINDS
    # Range noise added in quadrature is curved from neutral, and a 0.03 rad roll still
    # moves the frames' roll estimates less than linearly (0.48 of the oracle's 0.57
    # held-out gain after three steps, 0.58 after five): five Gauss-Newton steps. The
    # folds follow the full-data fit until the last one (fit.fit_many): fewer replays; a
    # mounting candidate is a new cast (~0.05 s), the rest ~0.02 s.
    gn_iterations = 5
    shared_jacobian = True

    def __init__(self, log: RobotLog, scene_model, base: LidarConfig,
                 effects: Mapping[str, Effect]) -> None:
        self.effects = effects
        frames = np.asarray(log.lidar_xyz, dtype=np.float64)
        if frames.ndim != 4 or len(frames) < 8:
            raise LogFormatError(f"log {log.path}: {len(frames)} /lidar/points frames; the "
                                 "lidar channel needs at least 8 (10 Hz expected)")
        # The declared scan's gate is kept (a log of the sensor's own window, [0.1, 30] m,
        # was replayed through the training gate [0.3, 1.5] m before).
        scan = scan_for(frames.shape[1:3], base.scan)
        self.base = replay_config(dataclasses.replace(base, scan=scan))
        self.gate = scan.range_gate
        ranges = np.linalg.norm(frames, axis=-1)
        ranges[~np.isfinite(ranges)] = np.inf
        flat = np.nan_to_num(frames, nan=-7.0).reshape(len(frames), -1)
        self._frozen = np.r_[False, np.all(flat[1:] == flat[:-1], axis=1)]
        live = np.flatnonzero(~self._frozen)
        use = live[np.unique(np.linspace(0, len(live) - 1, min(MAX_FRAMES, len(live)))
                             .round().astype(int))]
        pos, quat, pose_t = self._poses(log, log.lidar_t[use])
        self.directions = torch.as_tensor(ray_directions(scan), dtype=torch.float64)
        self.caster = FrameCaster(scene_model, pos, quat_to_mat(quat), self.directions)
        clean, _ = self.caster.cast(CleanModel(self.directions, len(use)))
        raw = clean[..., 0]
        valid0 = torch.isfinite(gate(raw, self.gate))
        edge = (max_neighbour_gap(raw) > self.base.noise.edge_threshold) & valid0
        a, e = raw.shape[1:]
        # Every statistic reads pixels with a clean in-gate return only (a third of a
        # frame here): stages and sums run on those, flattened.
        self._index = valid0.reshape(-1).nonzero()[:, 0]
        self._frame = self._index // (a * e)
        self._num_frames = len(use)
        self._r0 = raw.reshape(-1)[self._index]
        self._edge = edge.reshape(-1)[self._index]
        self._interior = ~self._edge
        self._sens, self._smooth = self._sensitivity()
        self._th = Thresholds(CLOSE, MIXED, self.gate)
        self._counts = self._per_frame(torch.stack([self._interior, self._edge], dim=1)
                                       .to(torch.float64)).clamp(min=1.0)
        measured = torch.as_tensor(ranges[use]).reshape(-1)[self._index]
        self._stat_meas = self._stats(point_moments(measured, self._r0, self._th))
        self._freeze_windows = np.floor((log.lidar_t - log.lidar_t[0]) / FREEZE_WINDOW_S)
        self._freeze_meas = self._windowed(self._frozen.astype(float))
        n_win = len(self._freeze_meas)
        t_use, t_win = log.lidar_t[use], log.lidar_t[0] + FREEZE_WINDOW_S * np.arange(n_win)
        k = len(KINDS) - 1
        self.times = np.concatenate([np.repeat(t_use, k), t_win])
        self.joint = np.concatenate([np.tile(np.arange(k), len(use)), np.full(n_win, k)])
        self._num_frames_all = len(frames)
        self.casts = CandidateCasts(self.caster, self.directions, self._index, self.gate,
                                    self.base.noise, pose_t,
                                    (log.pose_t, log.pose_pos, log.pose_quat))
        self._gaps: OrderedDict = OrderedDict()
        # One fixed normal per pixel: the Gaussian range noise of every candidate.
        z = torch.randn(self._r0.shape, generator=torch.Generator().manual_seed(SEED + 1),
                        dtype=torch.float64)
        self._stages = ExpectedStages(self._r0, z, self._th)
        self._scale = np.ones(len(KINDS))
        base_res = self.residuals([{}])[0]
        # Noise floors, and every kind weighted as if it had one row per analysed frame:
        # the frozen share has one row per window (10 in a 10 s log against 80 per
        # frame kind), so unweighted a latency moved 3% of the channel's SSE at most.
        rows = np.bincount(self.joint, minlength=len(KINDS))
        floors = np.array([_noise_floor(base_res[self.joint == i]) for i in range(len(KINDS))])
        # The frozen share's floor is its binomial spread, not the differences of ~10
        # windows (a 10 s null log: residual RMS 1.6 such floors; latency's null
        # threshold ranged 0.04-0.23 over logs).
        share = max(float(self._frozen[1:].mean()), self.base.noise.freeze_prob,
                    1.0 / len(frames))
        per_window = len(frames) / len(self._freeze_meas)
        floors[-1] = np.sqrt(share * (1.0 - share) / per_window)
        # The count kinds' floors at most FLOOR_CAP times their binomial spread under the
        # baseline: a hidden effect that varies from frame to frame inflates the floor of
        # its own baseline residual (a mounting rotation's surface swaps: dropout 2.7x,
        # spurious 3.5x the spread), and a kind so de-weighted let a second, absent name
        # (spurious returns) trade it for the edge statistics' footprint gap.
        floors[COUNT_KINDS] = np.minimum(floors[COUNT_KINDS],
                                         FLOOR_CAP * self._binomial_floors())
        self._scale = floors * np.sqrt(rows / len(use))

    @staticmethod
    def _poses(log: RobotLog, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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
        return log.pose_pos[idx], log.pose_quat[idx], log.pose_t[idx]

    def _binomial_floors(self) -> np.ndarray:
        """Of the count kinds (:data:`COUNT_KINDS`), the RMS over analysed frames of their
        sampling spread under the baseline model: sqrt(sum p (1 - p)) / n over each frame's
        pixels, p the pixel's expected outcome probability."""
        m = self._stages.moments(self.base.noise, self.casts.footprint())
        inner, edge = self._interior.to(torch.float64), self._edge.to(torch.float64)
        stray = m.valid - m.close
        var = self._per_frame(torch.stack([m.valid * (1 - m.valid) * inner,
                                           stray * (1 - stray) * inner,
                                           m.valid * (1 - m.valid) * edge,
                                           m.mixed * (1 - m.mixed) * edge], dim=1))
        n = self._counts[:, [0, 0, 1, 1]]
        spread = torch.sqrt((var / n ** 2).mean(dim=0)).numpy()
        # At least one pixel's share of a frame: a baseline without that artifact (p = 0
        # on every pixel) has no spread, and its floor (cap) collapsed to 1e-9, so that
        # a handful of measured dropouts read as 10^6 floors.
        pixel = torch.sqrt((1.0 / n ** 2).mean(dim=0)).numpy()
        return np.maximum(spread, pixel)

    def _windowed(self, x: np.ndarray) -> np.ndarray:
        w = self._freeze_windows.astype(int)
        return np.bincount(w, weights=x) / np.bincount(w)

    def _sensitivity(self) -> tuple[torch.Tensor, torch.Tensor]:
        """Per selected pixel: [d range / d roll, pitch, yaw of the mounting (m/rad), 1]
        (central differences of clean casts rotated by +-SENS_STEP), zeros where the
        range is not linear in the rotation out to +-LINEAR_SPAN: an edge, a miss, a
        surface swap, or a slope at the span off the local one by over SLOPE_TOLERANCE.
        With the local test alone, a 0.03 rad roll moved the frames' roll estimate by
        a third of itself and the fit stalled at a fifth of it."""
        smooth = self._interior.clone()
        cols = []
        for axis in range(3):
            slope = []
            for step in (SENS_STEP, LINEAR_SPAN):
                cast = []
                for sign in (1.0, -1.0):
                    rpy = [0.0, 0.0, 0.0]
                    rpy[axis] = sign * step
                    cfg = dataclasses.replace(NEUTRAL_TRAINING_NOISE, calib_fixed_rpy=tuple(rpy))
                    noise = TrainingNoise(cfg, self.directions, self._num_frames, self.gate)
                    r = self.caster.cast(noise)[0][..., 0].reshape(-1)[self._index]
                    smooth &= (r - self._r0).abs() < SMOOTH * step / SENS_STEP
                    cast.append(r)
                slope.append(torch.nan_to_num((cast[0] - cast[1]) / (2 * step), nan=0.0,
                                              posinf=0.0, neginf=0.0))
            local, wide = slope
            smooth &= (wide - local).abs() <= SLOPE_TOLERANCE * local.abs() + 0.05
            cols.append(local)
        x = torch.stack([*cols, torch.ones_like(self._r0)], dim=1)
        return torch.where(smooth[:, None], x, torch.zeros_like(x)), smooth.to(torch.float64)

    def _stats(self, m: Moments) -> np.ndarray:
        """Per-pixel moments at the selected pixels -> (F, K-1) frame statistics (ratio
        statistics as ratios of the expected sums).

        The geometry kinds register each frame: the least-squares mounting rotation
        (with a range offset) that explains its range residual on smooth interior
        pixels through their slopes. Linear in the candidate's rotation, so a
        Gauss-Newton step lands: the thin bars' surface swaps (what the per-pixel
        statistics see of a rotation) made the fit stall at a fifth of the oracle's gain.
        """
        inner, edge = self._interior.to(torch.float64), self._edge.to(torch.float64)
        x = self._sens
        w, dw = m.close * self._smooth, m.d_close * self._smooth
        outer = (x[:, :, None] * x[:, None, :]).reshape(len(x), -1)
        cols = [m.close * inner, m.d_close * inner, m.d2_close * inner, m.valid * inner,
                m.close * inner, m.valid * edge, m.mixed * edge]
        s = self._per_frame(torch.cat([torch.stack(cols, dim=1), w[:, None] * outer,
                                       dw[:, None] * x], dim=1))
        n = s[:, 0].clamp(min=1e-9)
        bias = s[:, 1] / n
        spread = torch.sqrt((s[:, 2] / n - bias ** 2).clamp(min=0.0))
        n_int, n_edge = self._counts[:, 0], self._counts[:, 1]
        normal = s[:, 7:23].reshape(-1, 4, 4) + REGISTRATION_RIDGE * torch.eye(4,
                                                                               dtype=s.dtype)
        rotation = torch.linalg.solve(normal, s[:, 23:27])[:, :3]
        out = [bias, spread, 1.0 - s[:, 3] / n_int, (s[:, 3] - s[:, 4]) / n_int,
               1.0 - s[:, 5] / n_edge, s[:, 6] / n_edge]
        return torch.cat([torch.stack(out, dim=1), rotation], dim=1).numpy()

    def _per_frame(self, x: torch.Tensor) -> torch.Tensor:
        """(M, C) per-pixel values -> (F, C) sums over each analysed frame's pixels."""
        out = torch.zeros((self._num_frames, x.shape[1]), dtype=torch.float64)
        return out.index_add_(0, self._frame, x)

    def config(self, values: Mapping[str, Mapping[str, float]]) -> LidarConfig:
        cfg = self.base
        for name, params in values.items():
            effect = self.effects[name]
            cfg = effect.apply_lidar(cfg, effect.check(params))
        return cfg

    def delay(self, values: Mapping[str, Mapping[str, float]]) -> float:
        """The frame latency [s] of a candidate: the sum of its effects' ``frame_delay``
        parameters (``lidar_latency``; replay only, the simulator's lidar has none)."""
        out = 0.0
        for name, params in values.items():
            key = self.effects[name].extra.get("frame_delay")
            if key is not None:
                out += float(params.get(key, 0.0))
        return out

    def predict(self, cfg: LidarConfig, footprint: bool = True, delay: float = 0.0
                ) -> tuple[np.ndarray, np.ndarray]:
        """(stats (F, K-1), frozen share per window) of the model ``cfg`` with frames
        ``delay`` s older than their stamps: the expected per-pixel outcomes of its range
        stages (:mod:`.expected`) on the beam footprint at its cone and latency
        (interpolated between grid nodes, :mod:`.casts`), moved by the single-ray
        statistics' change from the baseline's mounting to ``cfg``'s at that latency
        (the module docstring). ``footprint=False``: on the simulator's own single
        dithered ray instead (what the training model predicts)."""
        noise, base = cfg.noise, self.base.noise
        frozen = self._windowed(freeze_share(noise, self._num_frames_all).numpy())
        if not footprint:
            return self._stats(self._stages.moments(noise, self.casts.single(noise, delay))), \
                frozen
        stats = sum(w * self._stats(self._stages.moments(noise, self.casts.footprint(node)))
                    for node, w in self.casts.nodes(noise.cone_angle, delay))
        if (noise.calib_fixed_rpy, noise.calib_fixed_xyz) != (base.calib_fixed_rpy,
                                                              base.calib_fixed_xyz):
            # The mounting's change through the single ray at the baseline's cone and the
            # candidate's latency (the cone's and latency's own change are the footprint's).
            at_cone = dataclasses.replace(noise, cone_angle=base.cone_angle)
            stats = stats + (self._stats(self._stages.moments(
                at_cone, self.casts.single(at_cone, delay)))
                - self._single_home(at_cone, delay))
        return stats, frozen

    def _single_home(self, noise, delay: float) -> np.ndarray:
        """Single-ray statistics of the stage parameters of ``noise`` at the baseline's
        mounting, frames ``delay`` s late, cached: a mounting fit evaluates ~40 candidates
        with the same stage parameters."""
        base = self.base.noise
        home = dataclasses.replace(noise, calib_fixed_rpy=base.calib_fixed_rpy,
                                   calib_fixed_xyz=base.calib_fixed_xyz)
        if (home, delay) in self._gaps:
            self._gaps.move_to_end((home, delay))
            return self._gaps[(home, delay)]
        out = self._stats(self._stages.moments(home, self.casts.single(home, delay)))
        self._gaps[(home, delay)] = out
        if len(self._gaps) > GAP_CACHE:
            self._gaps.popitem(last=False)
        return out

    def residuals_of(self, stats: np.ndarray, frozen: np.ndarray) -> np.ndarray:
        """Rows (in noise floors, ordered as :attr:`joint`) of a prediction of
        :meth:`predict` against the measured frames."""
        res = np.concatenate([(stats - self._stat_meas).reshape(-1), frozen - self._freeze_meas])
        return res / self._scale[self.joint]

    def residuals(self, candidates: Sequence[Mapping]) -> np.ndarray:
        out = [self.residuals_of(*self.predict(self.config(values), delay=self.delay(values)))
               for values in candidates]
        return np.stack(out) if out else np.zeros((0, self.times.size))

