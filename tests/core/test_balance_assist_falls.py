"""The ``falls`` fade rule of the balance assist: per-env scales moved by episode ends,
their closed-form steps, the equilibrium failure rate, and an env that uses it."""

import pytest
import torch

from sparsetrav.core.env.balance_assist import BalanceAssist, BalanceAssistConfig
from sparsetrav.core.env.factory import make_env


def _assist(**kw) -> BalanceAssist:
    cfg = BalanceAssistConfig(enabled=True, fade_rule="falls", fade_level=0.5, **kw)
    return BalanceAssist(cfg, base_body=1, foot_bodies=torch.tensor([2]))


def test_falls_scale_starts_at_the_level_rule_and_steps_per_episode():
    a = _assist(falls_step_up=0.2, falls_step_down=0.05)
    levels = torch.tensor([0.0, 0.25, 0.5], dtype=torch.float64)
    torch.testing.assert_close(a.scale(levels), torch.tensor([1.0, 0.5, 0.0],
                                                             dtype=torch.float64))
    ids = torch.tensor([0, 1, 2])
    a.update(ids, torch.tensor([False, True, True]), levels)
    torch.testing.assert_close(a.scale(levels), torch.tensor([0.95, 0.7, 0.2],
                                                             dtype=torch.float64))
    # Twenty episodes without a failure from 0.95: 0.95 - 20 * 0.05 < 0, clamped to 0,
    # whatever the level (the terrain level no longer drives it).
    for _ in range(20):
        a.update(torch.tensor([0]), torch.tensor([False]), levels)
    assert a.scale(levels)[0].item() == 0.0
    assert a.scale(torch.zeros(3, dtype=torch.float64))[0].item() == 0.0
    # Only the ended envs move.
    before = a.scale(levels).clone()
    a.update(torch.tensor([1]), torch.tensor([True]), levels)
    assert a.scale(levels)[1].item() == pytest.approx(0.9)
    assert a.scale(levels)[[0, 2]].tolist() == before[[0, 2]].tolist()


def test_level_rule_ignores_episode_ends():
    a = BalanceAssist(BalanceAssistConfig(enabled=True, fade_level=0.5), 1, torch.tensor([2]))
    levels = torch.tensor([0.25], dtype=torch.float64)
    a.update(torch.tensor([0]), torch.tensor([True]), levels)
    assert a.scale(levels).item() == pytest.approx(0.5)
    assert a.falls_scale is None


def test_falls_rule_settles_at_the_closed_form_failure_rate():
    # A policy that falls with probability 1 - s at assist s: the scale settles where the
    # failure rate is p* = down / (up + down) = 0.2 (module docstring).
    a = _assist(falls_step_up=0.2, falls_step_down=0.05)
    n = 512
    levels = torch.zeros(n, dtype=torch.float64)
    gen = torch.Generator().manual_seed(0)
    ids = torch.arange(n)
    fails = total = 0
    for episode in range(400):
        s = a.scale(levels)
        fell = torch.rand(n, generator=gen, dtype=torch.float64) < (1.0 - s)
        a.update(ids, fell, levels)
        if episode >= 200:  # after the transient
            fails += int(fell.sum())
            total += n
    rate = fails / total
    # Binomial sd over 102 400 episodes ≈ 0.0013; correlation between episodes of one env
    # widens it: 0.02 is a loose but failing bound (0.25 or 0.15 would fail).
    assert rate == pytest.approx(0.2, abs=0.02)
    assert a.scale(levels).mean().item() == pytest.approx(0.8, abs=0.05)


def test_bad_fade_rule_names_the_field():
    with pytest.raises(ValueError, match=r"balance_assist\.fade_rule"):
        BalanceAssistConfig(fade_rule="time")


def test_env_moves_the_falls_scale_on_failures():
    # Ducking with the falls rule, zero actions, no assist at start (level 0.5): the robot
    # falls, each fall raises that env's scale by the step.
    env = make_env("ducking", num_envs=4, overrides=[
        "task.lidar=false", "task.terrain_variants=2", "task.balance_assist.fade_rule=falls",
        "task.balance_assist.falls_step_up=0.25", "env.curriculum.initial_level=0.5",
        "env.curriculum.step_up=0", "env.curriculum.step_down=0", "env.sim.nthread=1"])
    env.get_observations()
    assert env.assist.scale(env.curriculum.levels).tolist() == [0.0] * 4
    actions = torch.zeros(env.num_envs, env.num_actions)
    falls = torch.zeros(env.num_envs)
    for _ in range(150):  # 3 s; the unassisted zero-action stance falls within ~1 s
        _, _, done, _ = env.step(actions)
        falls += (done & env.terminated).float()
    expected = (falls * 0.25).clamp(max=1.0).double()
    assert falls.sum() > 0
    torch.testing.assert_close(env.assist.scale(env.curriculum.levels), expected)


def test_no_assist_when_the_curriculum_is_off():
    # Evaluation runs with the curriculum off (level 1): a falls-rule config must not turn
    # the assist back on after falls.
    env = make_env("ducking", num_envs=2, overrides=[
        "task.lidar=false", "task.terrain_variants=2", "task.balance_assist.fade_rule=falls",
        "env.curriculum.enabled=false", "env.sim.nthread=1"])
    env.get_observations()
    actions = torch.zeros(env.num_envs, env.num_actions)
    falls = 0
    for _ in range(100):
        _, _, done, _ = env.step(actions)
        falls += int((done & env.terminated).sum())
    assert falls > 0
    assert env.assist.scale(env.curriculum.levels).abs().sum() == 0


def test_only_successes_at_low_assist_move_the_curriculum():
    a = _assist(promote_max_scale=0.1)
    levels = torch.zeros(4, dtype=torch.float64)
    a.falls_scale = torch.tensor([0.0, 0.1, 0.15, 1.0], dtype=torch.float64)
    success = torch.tensor([True, True, True, False])
    credited = a.credited(torch.arange(4), success, levels)
    assert credited.tolist() == [True, True, False, False]
    # the default credits every success; so does a disabled assist
    assert _assist().credited(torch.arange(4), success, levels).tolist() == success.tolist()
    off = BalanceAssist(BalanceAssistConfig(enabled=False, fade_rule="falls",
                                            promote_max_scale=0.0), 1, torch.tensor([2]))
    assert off.credited(torch.arange(4), success, levels).tolist() == success.tolist()


def test_promote_max_scale_is_refused_where_it_would_trap_the_curriculum():
    with pytest.raises(ValueError, match="promote_max_scale=0.5 needs fade_rule=falls"):
        BalanceAssistConfig(enabled=True, promote_max_scale=0.5)
    with pytest.raises(ValueError, match=r"promote_max_scale=1.5: must be in \[0, 1\]"):
        BalanceAssistConfig(enabled=True, fade_rule="falls", promote_max_scale=1.5)


def test_an_env_promotes_only_on_unassisted_successes():
    """Through the env: with promote_max_scale=0 a success of an assisted env leaves its
    level where it was; the same success unassisted promotes it."""
    env = make_env("ducking", 2, ["task.lidar=false", "task.terrain_variants=2",
                                  "task.curriculum_levels=2",
                                  "task.balance_assist.fade_rule=falls",
                                  "task.balance_assist.promote_max_scale=0.0",
                                  "env.curriculum.rule=step"])
    levels = env.curriculum.levels
    env.assist.scale(levels)  # the per-env scales exist from here
    env.assist.falls_scale[:] = torch.tensor([0.5, 0.0], dtype=torch.float64)
    ids = torch.arange(2)
    before = levels.clone()
    credited = env.assist.credited(ids, torch.tensor([True, True]), levels)
    env.curriculum.update(ids, credited, torch.tensor([False, False]))
    assert env.curriculum.levels[0] == before[0]
    assert env.curriculum.levels[1] > before[1] or before[1] == 1.0
