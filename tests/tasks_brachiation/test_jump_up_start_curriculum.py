"""Jump-up's start curriculum: near the bar with a tenth of the paper's position spread at
level 0, the paper's start (0.35 m behind the bar, ±0.5 m) from ``start_ramp_level``."""

import pytest
import torch

from sparsetrav.tasks.brachiation.jump_up import JumpUp, JumpUpConfig

SPREAD = 0.5  # InitialStateRandomization.base_position, the paper's ±0.5 m


def _start_x(env, level: float, resets: int = 4) -> torch.Tensor:
    """Base x of every env after ``resets`` resets at ``level`` [m] (env-local frame)."""
    ids = torch.arange(env.num_envs)
    env.curriculum.levels[:] = level
    xs = []
    for _ in range(resets):
        env.task.reset(env, ids)
        xs.append(env.backend.qpos[:, 0].clone())
    return torch.cat(xs)


@pytest.mark.parametrize("level, centre, half_width", [
    (0.0, -0.2, 0.1 * SPREAD),
    (0.25, -0.275, 0.55 * SPREAD),  # halfway along the ramp: both move linearly
    (0.5, -0.35, SPREAD),
    (1.0, -0.35, SPREAD),
])
def test_start_position_and_spread_follow_the_level(make_env, level, centre, half_width):
    env = make_env(JumpUp, JumpUpConfig, num_envs=32, dr=True)
    x = _start_x(env, level)  # 128 uniform draws on centre ± half_width
    assert (x - centre).abs().max() <= half_width + 1e-9
    # Mean of 128 uniform draws: sd = half_width / sqrt(3 * 128); 5 sd bound.
    assert abs(x.mean().item() - centre) < 5 * half_width / (3 * 128) ** 0.5
    # Range: both ends within 10 % of the edges, each missed with prob 0.95^128 < 2e-3.
    assert x.max() - x.min() > 1.8 * half_width


def test_without_randomization_the_start_is_exact(make_env):
    env = make_env(JumpUp, JumpUpConfig, num_envs=4, dr=False)
    for level, x in ((0.0, -0.2), (1.0, -0.35)):
        assert torch.allclose(_start_x(env, level, resets=1),
                              torch.full((4,), x, dtype=torch.float64))


@pytest.mark.parametrize("field, value", [("start_spread_easy", 1.5), ("start_ramp_level", 0.0)])
def test_bad_start_curriculum_fields_name_themselves(field, value):
    with pytest.raises(ValueError, match=field):
        JumpUpConfig(**{field: value})
