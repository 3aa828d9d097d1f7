"""The ladder pool's curriculum levels: ``terrain_levels=8`` gives 8 distinct terrain levels
(one per 1/7 of level, reached by the windowed curriculum's default step); the default 4
levels put every level below 1/6 on the level-0 ladders."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from sparsetrav.tasks.brachiation.ladder_scene import LadderScene
from sparsetrav.tasks.brachiation.terrain.ladder import BRACHIATION_LADDER, LadderConfig


def _pool_levels_of(scene: LadderScene, levels) -> list[float]:
    chosen = scene.pool.variants_for_levels(torch.tensor(levels, dtype=torch.float64),
                                            generator=torch.Generator().manual_seed(0))
    return scene.levels[chosen].tolist()


@pytest.mark.parametrize("config", [LadderConfig(), BRACHIATION_LADDER])
def test_eight_levels_give_eight_distinct_terrains(config):
    scene = LadderScene(config, 32, np.random.default_rng(0), num_levels=8)
    values, counts = np.unique(scene.levels.numpy(), return_counts=True)
    assert len(values) == 8 and (counts == 4).all()
    steps = [k / 7 for k in range(8)]
    assert _pool_levels_of(scene, steps) == pytest.approx(steps)
    # Distinct ladders too: the curriculum's parameter ranges open with the level.
    param = "height" if "height" in config.curriculum else "spacing"
    per_level = [getattr(scene, param)[scene.levels == v].max().item() for v in values]
    assert len(set(per_level)) == 8


def test_four_levels_share_the_level_zero_ladders_below_one_sixth():
    scene = LadderScene(LadderConfig(), 32, np.random.default_rng(0), num_levels=4)
    assert _pool_levels_of(scene, [0.0, 0.1, 0.16, 0.17]) == pytest.approx([0, 0, 0, 1 / 3])
