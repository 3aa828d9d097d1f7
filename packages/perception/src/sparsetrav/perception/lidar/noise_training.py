"""The training-time E1R noise model: the paper's section "Lidar Noise Model", to the letter.

Per refreshed frame and env, in this order:

1. Mounting calibration (drawn per episode at ``reset``): the sensor as mounted
   is the nominal sensor frame rotated by roll, pitch, yaw (about its x, y, z
   axes, ``R = Rz(yaw) Ry(pitch) Rx(roll)``, each ~ U(-5, 5) deg) and shifted by
   an offset (each axis ~ U(-2, 2) cm). Rays leave from the mounted origin
   along mounted directions, but the frame reports them in the NOMINAL frame
   (the robot does not know its calibration is off).
2. Direction dither: each pixel's ray is drawn uniformly over the solid angle
   of its 0.625 deg beam cone (:mod:`~sparsetrav.perception.lidar.cone`). The
   reported point lies along the pixel's nominal direction (a real pixel's
   calibrated direction), at the measured range.
3. Gaussian range noise, sigma = 2 cm, on every return.
4. Edge pixels, found on the ranges BEFORE range noise (the edge map is a
   property of the scene, so flat regions never become edges by noise): range
   differs from a 4-neighbour by more than 0.1 m, a no-return neighbour
   counting as far (:mod:`~sparsetrav.perception.lidar.grid_ops`). Each edge
   pixel is dropped (p = 0.05) or else mixed (p = 0.20; one uniform draw
   decides, so the choices exclude each other): ``r' = (1 - t) r + t r_bg``
   with r the noisy range, t ~ U(0, 0.7), r_bg = farthest 4-neighbour range
   (noise-free) clamped to ``max_range`` (the datasheet's 30 m; a no-return
   neighbour counts as ``max_range``).
5. Outliers: 1% of the remaining returns; of these, ``outlier_corrupt_fraction``
   (0.5) are CORRUPTED, their range replaced by a draw from U(range gate) (a
   plausible but wrong return), the rest dropped to no return.
6. Frame freeze: a scheduled refresh is skipped with p = 0.1 (sensor delay);
   the env keeps its previous frame. Resets never freeze.

The sensor then applies the range gate [0.3, 1.5] m and the -1 sentinel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

from sparsetrav.perception.lidar.cone import tangent_basis, uniform_cone_samples
from sparsetrav.perception.lidar.grid_ops import farthest_neighbour, max_neighbour_gap
from sparsetrav.perception.lidar.noise_base import NoiseModel


@dataclass(frozen=True)
class TrainingNoiseConfig:
    """The paper's training noise; every probability is per pixel unless stated."""

    enabled: bool = True
    """False: the clean model (no draws at all)."""
    cone_angle: float = math.radians(0.625)
    """FULL apex angle of the beam cone that directions are dithered in [rad]; 0 = no dither."""
    range_sigma: float = 0.02
    """Standard deviation of the Gaussian range noise [m]."""
    edge_threshold: float = 0.1
    """A pixel is an edge if its range differs from a 4-neighbour's by more than this [m]."""
    edge_drop_prob: float = 0.05
    """Probability that an edge pixel is dropped to no return."""
    edge_mix_prob: float = 0.20
    """Probability that an edge pixel is mixed with its background (exclusive with dropping)."""
    mix_t_max: float = 0.7
    """Mixing weight t ~ U(0, mix_t_max)."""
    max_range: float = 30.0
    """Clamp of the background range r_bg [m] (E1R datasheet maximum range)."""
    calib_rotation: float = math.radians(5.0)
    """Roll, pitch and yaw of the mounting error are each ~ U(-this, this) [rad], per episode."""
    calib_position: float = 0.02
    """Each axis of the mounting offset is ~ U(-this, this) [m], per episode."""
    outlier_prob: float = 0.01
    """Probability that a return is an outlier (dropped or corrupted)."""
    outlier_corrupt_fraction: float = 0.5
    """Share of outliers that are corrupted (range ~ U(gate)) rather than dropped."""
    freeze_prob: float = 0.1
    """Probability that a scheduled refresh is skipped (the previous frame is kept)."""
    range_bias: float = 0.0
    """Constant added to every return's range [m] (sysid ``lidar_range_bias``; 0 = none)."""
    calib_fixed_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """A fixed mounting error (roll, pitch, yaw) [rad] added to the per-episode draw
    (sysid ``lidar_mount_miscalibration``; zeros = none)."""
    calib_fixed_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """A fixed mounting offset (x, y, z) in the nominal sensor frame [m] added to the
    per-episode draw (sysid ``lidar_mount_offset``; zeros = none)."""

    def __post_init__(self) -> None:
        for name in ("edge_drop_prob", "edge_mix_prob", "outlier_prob",
                     "outlier_corrupt_fraction", "freeze_prob", "mix_t_max"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"TrainingNoiseConfig.{name}={value!r}: must lie in [0, 1]")
        if self.edge_drop_prob + self.edge_mix_prob > 1.0:
            raise ValueError("TrainingNoiseConfig: edge_drop_prob + edge_mix_prob = "
                             f"{self.edge_drop_prob + self.edge_mix_prob} > 1; the two "
                             "choices exclude each other, lower one of them")
        for name in ("cone_angle", "range_sigma", "edge_threshold", "calib_rotation",
                     "calib_position"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"TrainingNoiseConfig.{name}={getattr(self, name)!r}: "
                                 "must be >= 0 (SI units: rad, m)")
        if self.cone_angle >= math.pi / 2:
            raise ValueError(f"TrainingNoiseConfig.cone_angle={self.cone_angle!r}: the cone "
                             "angle is in rad (0.625 deg = 0.0109 rad)")
        if len(self.calib_fixed_rpy) != 3 or any(abs(a) >= math.pi
                                                  for a in self.calib_fixed_rpy):
            raise ValueError(f"TrainingNoiseConfig.calib_fixed_rpy={self.calib_fixed_rpy!r}: "
                             "give (roll, pitch, yaw) in rad, each in (-pi, pi)")
        if len(self.calib_fixed_xyz) != 3 or any(abs(a) > 1.0 for a in self.calib_fixed_xyz):
            raise ValueError(f"TrainingNoiseConfig.calib_fixed_xyz={self.calib_fixed_xyz!r}: "
                             "give (x, y, z) in m, each within 1 m")
        if not self.max_range > 0.0:
            raise ValueError(f"TrainingNoiseConfig.max_range={self.max_range!r}: must be > 0 [m]")


NEUTRAL_TRAINING_NOISE = TrainingNoiseConfig(
    cone_angle=0.0, range_sigma=0.0, edge_drop_prob=0.0, edge_mix_prob=0.0,
    calib_rotation=0.0, calib_position=0.0, outlier_prob=0.0, freeze_prob=0.0)
"""Enabled but with every effect at zero: reproduces the clean frame exactly."""


def rotation_rpy(angles: torch.Tensor) -> torch.Tensor:
    """(..., 3, 3) = Rz(yaw) Ry(pitch) Rx(roll) for angles (..., 3) = (roll, pitch, yaw)."""
    cr, cp, cy = torch.cos(angles).unbind(-1)
    sr, sp, sy = torch.sin(angles).unbind(-1)
    rows = [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
            sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
            -sp, cp * sr, cp * cr]
    return torch.stack(rows, dim=-1).reshape(*angles.shape[:-1], 3, 3)


class TrainingNoise(NoiseModel):
    """The training model for ``num_envs`` envs (see the module docstring).

    Attributes:
        calib_angles: (N, 3) roll, pitch, yaw of each env's mounting error [rad].
        calib_offset: (N, 3) mounting offset in the nominal sensor frame [m].
    """

    samples_per_pixel = 1

    def __init__(self, cfg: TrainingNoiseConfig, directions: torch.Tensor, num_envs: int,
                 range_gate: tuple[float, float],
                 generator: torch.Generator | None = None) -> None:
        super().__init__(cfg, directions, num_envs, range_gate, generator)
        e_az, e_el = tangent_basis(directions.reshape(-1, 3))
        self._cm = tuple(v.T.contiguous()[None] for v in (directions.reshape(-1, 3), e_az, e_el))
        dtype = directions.dtype
        self.calib_angles = torch.zeros(num_envs, 3, dtype=dtype, device=self.device)
        self.calib_offset = torch.zeros(num_envs, 3, dtype=dtype, device=self.device)
        self._calib_rot = torch.eye(3, dtype=dtype, device=self.device).repeat(num_envs, 1, 1)
        # Only a non-zero fixed error takes the rotation path: zeros stay bit-identical.
        self._fixed_rotation = any(float(a) != 0.0 for a in cfg.calib_fixed_rpy)
        self._fixed_offset = any(float(a) != 0.0 for a in cfg.calib_fixed_xyz)
        self.reset(torch.arange(num_envs, device=self.device))

    def _rand(self, *shape: int, dtype: torch.dtype | None = None) -> torch.Tensor:
        return torch.rand(shape, generator=self.generator, device=self.device,
                          dtype=self.directions.dtype if dtype is None else dtype)

    def _bernoulli_ids(self, n: int, p: float) -> torch.Tensor:
        """Indices in [0, n) each chosen independently with probability p.

        Gaps between successive successes of a Bernoulli(p) sequence are
        Geometric(p), so drawing the gaps costs O(n p) instead of n uniforms.
        """
        if n == 0 or p <= 0:
            return torch.zeros(0, dtype=torch.long, device=self.device)
        if p >= 1:
            return torch.arange(n, device=self.device)
        chunks, end = [], -1
        while end < n:
            k = int(n * p + 6 * math.sqrt(n * p) + 16)
            u = torch.rand(k, generator=self.generator, dtype=torch.float64, device=self.device)
            gaps = torch.floor(torch.log1p(-u) / math.log1p(-p)).to(torch.long) + 1
            ids = end + torch.cumsum(gaps, dim=0)
            chunks.append(ids)
            end = int(ids[-1])
        ids = torch.cat(chunks)
        return ids[ids < n]

    def reset(self, env_ids: torch.Tensor) -> None:
        """Draw a new mounting calibration for these envs (a new episode)."""
        cfg, n = self.cfg, len(env_ids)
        if not cfg.enabled or n == 0:
            return
        if cfg.calib_rotation > 0 or self._fixed_rotation:
            angles = torch.zeros((n, 3), dtype=self.directions.dtype, device=self.device)
            if cfg.calib_rotation > 0:
                angles = (2.0 * self._rand(n, 3) - 1.0) * cfg.calib_rotation
            if self._fixed_rotation:
                angles = angles + torch.tensor(cfg.calib_fixed_rpy, dtype=angles.dtype,
                                               device=self.device)
            self.calib_angles[env_ids] = angles
            self._calib_rot[env_ids] = rotation_rpy(angles)
        if cfg.calib_position > 0 or self._fixed_offset:
            offset = torch.zeros((n, 3), dtype=self.calib_offset.dtype, device=self.device)
            if cfg.calib_position > 0:
                offset = (2.0 * self._rand(n, 3) - 1.0) * cfg.calib_position
            if self._fixed_offset:
                offset = offset + torch.tensor(cfg.calib_fixed_xyz, dtype=offset.dtype,
                                               device=self.device)
            self.calib_offset[env_ids] = offset

    def rays(self, env_ids: torch.Tensor
             ) -> tuple[torch.Tensor | None, torch.Tensor | None, torch.Tensor]:
        """(origin offsets (n, 3) | None, mounting rotations (n, 3, 3) | None, directions).

        Directions are (n or 1, P, 1, 3) in the MOUNTED frame; the rotation maps
        them to the nominal frame (the sensor folds it into the site rotation,
        saving a pass over every ray).
        """
        cfg, n = self.cfg, len(env_ids)
        if not cfg.enabled:
            return None, None, self.directions.reshape(1, -1, 1, 3)
        dirs = self.directions.reshape(1, -1, 3)
        if cfg.cone_angle > 0:
            cos_t, phi = uniform_cone_samples((n, dirs.shape[1]), cfg.cone_angle,
                                              self.generator, dirs.dtype, self.device)
            sin_t = torch.sqrt(torch.clamp(1.0 - cos_t * cos_t, min=0.0))
            # Component-major (n, 3, P): every op runs on contiguous rows (a trailing
            # axis of 3 is the slow path of broadcasting).
            d, e_az, e_el = self._cm
            cm = (cos_t[:, None] * d + (sin_t * torch.cos(phi))[:, None] * e_az
                  + (sin_t * torch.sin(phi))[:, None] * e_el)
            dirs = cm.transpose(1, 2)
        rotated = cfg.calib_rotation > 0 or self._fixed_rotation
        rotation = self._calib_rot[env_ids] if rotated else None
        shifted = cfg.calib_position > 0 or self._fixed_offset
        offset = self.calib_offset[env_ids] if shifted else None
        return offset, rotation, dirs[:, :, None]

    def ranges(self, env_ids: torch.Tensor, dist: torch.Tensor,
               geom: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(n, A, E, 1) ray distances [m] (inf = miss) -> noisy ranges (n, A, E), geoms.

        Rare events (edge pixels, outliers) are handled on index lists, so their
        cost scales with their number, not with the frame.
        """
        del env_ids
        cfg = self.cfg
        r, geom = dist[..., 0], geom[..., 0]
        if not cfg.enabled:
            return r, geom
        flat_r = r.reshape(-1)
        out = r.clone()
        flat = out.view(-1)
        dropped: list[torch.Tensor] = []
        if cfg.range_sigma > 0:
            # Only returns get noise (inf stays inf): draw for them alone, most rays miss.
            hits = torch.isfinite(flat_r).nonzero()[:, 0]
            flat[hits] += cfg.range_sigma * torch.randn(len(hits), generator=self.generator,
                                                        dtype=r.dtype, device=self.device)
        if cfg.range_bias != 0.0:
            # Every return, before edge mixing and outliers (the bias is the ranging's own).
            flat[torch.isfinite(flat_r)] += cfg.range_bias
        if cfg.edge_drop_prob > 0 or cfg.edge_mix_prob > 0:
            # nan gap (no return) compares False: only returns can be edge pixels.
            edges = (max_neighbour_gap(r) > cfg.edge_threshold).view(-1).nonzero()[:, 0]
            u = self._rand(len(edges))
            dropped.append(edges[u < cfg.edge_drop_prob])
            mix = edges[(u >= cfg.edge_drop_prob) & (u < cfg.edge_drop_prob + cfg.edge_mix_prob)]
            if len(mix):
                t = self._rand(len(mix), dtype=r.dtype) * cfg.mix_t_max
                background = farthest_neighbour(r, cfg.max_range).view(-1)[mix]
                flat[mix] = (1.0 - t) * flat[mix] + t * background
        if cfg.outlier_prob > 0:
            returns = torch.isfinite(flat_r)
            if dropped:
                returns[dropped[0]] = False  # already gone: not a return any more
            returns = returns.nonzero()[:, 0]
            candidates = returns[self._bernoulli_ids(len(returns), cfg.outlier_prob)]
            corrupt = self._rand(len(candidates)) < cfg.outlier_corrupt_fraction
            low, high = self.gate
            hit_ids = candidates[corrupt]
            flat[hit_ids] = low + (high - low) * self._rand(len(hit_ids), dtype=r.dtype)
            dropped.append(candidates[~corrupt])
        if dropped:
            gone = torch.cat(dropped)
            flat[gone] = float("inf")
            geom = geom.clone()
            geom.view(-1)[gone] = -1
        return out, geom

    def freeze(self, env_ids: torch.Tensor) -> torch.Tensor:
        """(n,) bool: which of these envs skip their scheduled refresh."""
        if not self.cfg.enabled or self.cfg.freeze_prob <= 0:
            return torch.zeros(env_ids.shape, dtype=torch.bool, device=self.device)
        return self._rand(len(env_ids)) < self.cfg.freeze_prob
