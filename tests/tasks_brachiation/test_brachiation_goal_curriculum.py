"""Brachiation goals move along the ladder with the curriculum level: the next bar at
level 0, any bar 1 .. n-2 from level 1."""

import torch

from sparsetrav.tasks.brachiation.brachiate import Brachiate, BrachiateConfig


def _goal_bars(env, level: float, resets: int = 12) -> torch.Tensor:
    task, ids = env.task, torch.arange(env.num_envs)
    env.curriculum.levels[:] = level
    bars = []
    for _ in range(resets):
        task.reset(env, ids)
        centres = task.ladder.of_env("centres")[:, :, :2]  # (N, B, 2)
        d = torch.linalg.norm(centres - task.goal.goal_xy[:, None], dim=-1)
        d[~task.ladder.of_env("valid")] = torch.inf
        bars.append(d.argmin(dim=1))
    return torch.cat(bars), task.ladder.of_env("num_bars")


def test_goal_is_the_next_bar_at_level_0_and_spreads_at_level_1(make_env):
    env = make_env(Brachiate, BrachiateConfig, num_envs=16, terrain_variants=4)
    bars, _ = _goal_bars(env, 0.0)
    assert (bars == 1).all()
    bars, n = _goal_bars(env, 1.0)
    n = n.repeat(12)
    assert (bars >= 1).all() and (bars <= n - 2).all()
    assert set(bars.tolist()) >= {1, 2, 3, 4}  # 192 draws over >= 4 bars each


def test_without_the_goal_curriculum_every_level_spreads(make_env):
    env = make_env(Brachiate, BrachiateConfig, num_envs=16, terrain_variants=4,
                   goal_curriculum=False)
    bars, _ = _goal_bars(env, 0.0)
    assert len(set(bars.tolist())) >= 4
