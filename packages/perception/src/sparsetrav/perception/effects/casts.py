"""The casts a lidar replay's candidates need, cached: single rays and beam footprints.

A candidate model differs from the baseline in its per-pixel stages (no new
cast), its mounting (rotation and offset: a new single-ray cast at its own
rays), its frame latency or its beam cone (a new footprint: the frames cast
from other poses, or with another cone). :class:`CandidateCasts` keeps what was
cast, so the ~40 candidates of a mounting fit and the folds of every fit share
their casts.

Footprints are cast on a grid, ``CONE_STEP`` in the cone's ratio to the
baseline's (1.0, 1.1, 1.2, ...) by ``DELAY_STEP`` in latency (0, 0.02 s, ...),
and the channel interpolates the statistics (bi)linearly between the nodes
around a candidate: a footprint is 16 rays a pixel (~2.3 s for 80 frames on the
shared machine), and a fit's Gauss-Newton steps, finite differences and folds
land on a few nodes instead of a new cast each. A latency is not taken through
the single ray as the mounting is (footprint + the single ray's change): the
sensor's 7 cm and 1.4 deg in 0.165 s moved edge pixels so far that the first-order
statistics were off by 1.6 floors of ``spurious`` returns, and a second name
(range noise 6 mm) filled the gap; through the footprint the latency is alone.
"""

from __future__ import annotations

import dataclasses
import math
from collections import OrderedDict

import numpy as np
import torch

from sparsetrav.perception.effects.expected import Footprint
from sparsetrav.perception.effects.footprint import FootprintLidar
from sparsetrav.perception.effects.replay import FrameCaster, poses_at
from sparsetrav.perception.lidar.noise_training import TrainingNoise, TrainingNoiseConfig

SEED = 12345  # the fixed draws every candidate shares (beam dither, footprint jitter)
CAST_CACHE = 64  # casts kept (a mounting fit casts ~40 rotations; one is ~1 MB)
CONE_STEP = 0.1  # grid of the footprint's cone, as a share of the baseline's cone
DELAY_STEP = 0.02  # s: grid of the footprint's frame latency (9 mm at the walks' 0.45 m/s)
BASE_NODE = (round(1.0 / CONE_STEP), 0)  # (cone node, delay node) of the baseline


class CandidateCasts:
    """Casts of the analysed frames for candidate noise configs.

    Attributes:
        caster: the frames' caster (poses of the analysed frames).
        index: the flattened pixels the statistics read.
        pose_t: (F,) stamps of the analysed frames' logged poses [s].
        track: (stamps, positions, w x y z quaternions) of every logged pose.
    """

    def __init__(self, caster: FrameCaster, directions: torch.Tensor, index: torch.Tensor,
                 range_gate: tuple[float, float], base: TrainingNoiseConfig,
                 pose_t: np.ndarray, track: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
        self.caster, self.directions, self.index = caster, directions, index
        self.gate, self.base = range_gate, base
        self.pose_t, self.track = pose_t, track
        self._single: OrderedDict[tuple, Footprint] = OrderedDict()
        self._foot: dict[tuple[int, int], Footprint] = {}

    def pose(self, delay: float) -> tuple[torch.Tensor, torch.Tensor] | None:
        """Where the sensor was when frames stamped with the analysed poses were taken
        ``delay`` s earlier (None: the logged poses themselves)."""
        if delay == 0.0:
            return None
        return poses_at(*self.track, self.pose_t - delay)

    def single(self, noise: TrainingNoiseConfig, delay: float = 0.0) -> Footprint:
        """The simulator's single dithered ray a pixel (:class:`TrainingNoise`: the same
        dither draws for every candidate) at ``noise``'s mounting, from the poses
        ``delay`` s before the stamps."""
        key = (noise.cone_angle, noise.calib_fixed_rpy, noise.calib_fixed_xyz,
               noise.max_range, delay)
        if key in self._single:
            self._single.move_to_end(key)
            return self._single[key]
        gen = torch.Generator().manual_seed(SEED)
        model = TrainingNoise(noise, self.directions, self.caster.num_frames, self.gate, gen)
        foot = Footprint(self.caster.cast(model, self.pose(delay))[0][..., 0], self.index,
                         noise.max_range)
        self._single[key] = foot
        if len(self._single) > CAST_CACHE:
            self._single.popitem(last=False)
        return foot

    def nodes(self, cone: float, delay: float) -> list[tuple[tuple[int, int], float]]:
        """((cone node, delay node), weight) pairs whose weighted statistics stand for a
        candidate's cone and latency: bilinear between the grid nodes around it."""
        base = self.base.cone_angle
        cone_w = (_between(cone / base / CONE_STEP) if base > 0.0 and cone != base
                  else [(BASE_NODE[0], 1.0)])
        delay_w = _between(delay / DELAY_STEP) if delay != 0.0 else [(0, 1.0)]
        return [((c, d), wc * wd) for c, wc in cone_w for d, wd in delay_w]

    def footprint(self, node: tuple[int, int] = BASE_NODE) -> Footprint:
        """The fused beam footprint (:class:`FootprintLidar`, fixed draws) at the baseline's
        mounting, the cone and latency of grid ``node``; cast on first use and kept."""
        if node not in self._foot:
            n = self.base
            if node[0] != BASE_NODE[0]:
                n = dataclasses.replace(n, cone_angle=n.cone_angle * node[0] * CONE_STEP)
            gen = torch.Generator().manual_seed(SEED)
            ids = torch.arange(self.caster.num_frames)
            model = FootprintLidar(n, self.directions, len(ids), self.gate, gen)
            dist, geom = self.caster.cast(model, self.pose(node[1] * DELAY_STEP))
            self._foot[node] = Footprint(model.fused(ids, dist, geom)[0], self.index,
                                         n.max_range)
        return self._foot[node]


def _between(x: float) -> list[tuple[int, float]]:
    """Grid nodes and linear weights around ``x`` (in grid steps): one node on it."""
    lo = math.floor(x + 1e-9)
    w = x - lo
    return [(lo, 1.0)] if w < 1e-9 else [(lo, 1.0 - w), (lo + 1, w)]
