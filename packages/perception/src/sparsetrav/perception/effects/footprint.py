"""The beam footprint with the training model's per-pixel stages: what a sensor frame is.

A real E1R return is fused over the beam's cone (0.625 deg). The training model
(:class:`TrainingNoise`) stands in for that with one ray dithered in the cone,
for throughput; its per-pixel stages (range noise and bias, edge drop and mix,
outliers, freezes, mounting error) carry the sensor's artifacts. This model
casts the validation model's footprint instead (16 stratified rays,
inverse-square fusion, :class:`ValidationNoise` with its own edge ramp, noise
and spurious draws off, not gated) and then applies the training stages with
no dither on the fused ranges. The synthetic truth is this model, and the lidar
replay predicts through its footprint, so a fitted artifact is the stage's own
value rather than the stage plus a correction for the single ray's missing
footprint (docs/sysid.md, "The beam footprint").
"""

from __future__ import annotations

import dataclasses
import math

import torch

from sparsetrav.perception.lidar.noise_training import TrainingNoise, TrainingNoiseConfig
from sparsetrav.perception.lidar.noise_validation import ValidationNoise, ValidationNoiseConfig


class FootprintLidar:
    """Footprint rays and fusion, then the training stages (a noise model for the caster).

    Attributes:
        train: the training stages (dither off; mounting rotation and offset on).
        foot: the footprint (its :meth:`~ValidationNoise.ranges` fuses, nothing else).
    """

    def __init__(self, noise: TrainingNoiseConfig, directions: torch.Tensor, n: int,
                 range_gate: tuple[float, float], generator: torch.Generator) -> None:
        self.train = TrainingNoise(dataclasses.replace(noise, cone_angle=0.0), directions,
                                   n, range_gate, generator)
        foot = ValidationNoiseConfig(cone_angle=noise.cone_angle, edge_peak_prob=0.0,
                                     range_sigma=0.0, spurious_prob=0.0)
        # Fused but not gated: the training stages see distances beyond the gate, as in the
        # simulator (the sensor gates last). Gated here, every pixel next to a surface past
        # 1.5 m was an edge mixed towards max_range: at silhouettes the truth dropped what
        # the model mixed (edge returns pulled far: 4% measured, 10% predicted).
        self.foot = ValidationNoise(foot, directions, n, (0.0, math.inf), generator)

    def rays(self, ids):
        offset, mount, _ = self.train.rays(ids)
        return offset, mount, self.foot.rays(ids)[2]

    def fused(self, ids, dist, geom) -> tuple[torch.Tensor, torch.Tensor]:
        """(n, A, E, S) sample distances -> fused distances (n, A, E) (inf = miss), geoms."""
        return self.foot.ranges(ids, dist, geom)

    def ranges(self, ids, dist, geom):
        fused, g = self.fused(ids, dist, geom)
        return self.train.ranges(ids, fused[..., None], g[..., None])

    def freeze(self, ids):
        return self.train.freeze(ids)
