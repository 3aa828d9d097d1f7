"""Overhead bars whose clearance and count follow a curriculum level, and the pool's levels.

At level ℓ an obstacle's clearance is drawn from the top part ``(hi − f·(hi − lo), hi)``
of the config's clearance range, f = floor + (1 − floor)·ℓ, and the count from
``(lo, lo + round(ℓ·(hi − lo)))`` (the ducking task's docstring, "Curriculum").
"""

from __future__ import annotations

import dataclasses

import numpy as np

from sparsetrav.tasks.ducking.terrain.overhead_bars import (
    OverheadBarsConfig,
    OverheadBarsInfo,
    OverheadBarsTerrain,
)


class LevelledOverheadBars:
    """:class:`OverheadBarsTerrain` whose clearance and obstacle count follow a level."""

    def __init__(self, config: OverheadBarsConfig, floor: float = 0.0) -> None:
        self.config, self.floor = config, floor

    def config_at(self, level: float) -> OverheadBarsConfig:
        c = self.config
        lo, hi = c.clearance
        opened = (self.floor + (1.0 - self.floor) * level) * (hi - lo)
        n_lo, n_hi = c.count
        return dataclasses.replace(c, clearance=(hi - opened, hi),
                                   count=(n_lo, n_lo + round(level * (n_hi - n_lo))))

    def build(self, scene, rng: np.random.Generator, level: float = 1.0) -> OverheadBarsInfo:
        return OverheadBarsTerrain(self.config_at(level)).build(scene, rng)


def pool_levels(variants: int, distinct: int) -> np.ndarray:
    """(variants,) sorted levels: ``min(distinct, variants)`` values evenly over [0, 1]
    (1 alone if that is one), the variants split over them as evenly as possible."""
    distinct = min(distinct, variants)
    values = np.linspace(0.0, 1.0, distinct) if distinct > 1 else np.ones(1)
    groups = np.array_split(np.arange(variants), distinct)
    return np.concatenate([np.full(len(g), v) for g, v in zip(groups, values, strict=True)])
