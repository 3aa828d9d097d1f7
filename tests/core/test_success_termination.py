"""A task's success pays ``success_bonus`` on the step its episode ends as a success and,
with ``end_on_success``, ends the episode there: a termination for rsl-rl (not a
time-out), a success for the curriculum and the logs."""

from __future__ import annotations

import pytest
import torch

from sparsetrav.core.env.factory import make_env

SMALL = ("task.lidar=false", "task.terrain_variants=2", "env.randomization.enabled=false")


def _env(*overrides):
    env = make_env("jump_down", 2, [*SMALL, *overrides])
    env.step(torch.zeros(env.num_envs, env.num_actions))
    return env


def _succeed_env0(env):
    """This step, env 0 counts as a success (env 1 does not)."""
    env.task.success = lambda e: torch.tensor([True, False])


def test_end_on_success_terminates_pays_the_bonus_and_promotes():
    env = _env("task.end_on_success=true", "task.success_bonus=50")
    assert "success" in env.rewards.names
    _succeed_env0(env)
    level = env.curriculum.levels.clone()
    _, reward, done, extras = env.step(torch.zeros(env.num_envs, env.num_actions))
    assert done.tolist() == [True, False]
    assert extras["time_outs"].tolist() == [False, False]  # no bootstrap of a success
    assert env.terminated.tolist() == [True, False]
    col = env.rewards.names.index("success")
    assert env.rewards.step_terms[:, col].tolist() == [50.0, 0.0]
    assert float(extras["log"]["Episode/success"]) == 1.0
    assert float(extras["log"]["Episode_Termination/success"]) == 1.0
    step_up = env.env_cfg.curriculum.step_up
    assert env.curriculum.levels[0] == pytest.approx(min(1.0, level[0] + step_up))
    assert env.episode_length_buf.tolist() == [0, 2]  # env 0 was reset
    assert reward[0] > reward[1] + 40.0


def test_without_end_on_success_the_bonus_waits_for_the_episode_end():
    env = _env("task.success_bonus=50", "task.episode_length_s=0.1")  # 5 steps
    _succeed_env0(env)
    col = env.rewards.names.index("success")
    for _ in range(3):
        _, _, done, _ = env.step(torch.zeros(env.num_envs, env.num_actions))
        assert not done.any()
        assert env.rewards.step_terms[:, col].tolist() == [0.0, 0.0]
    _, _, done, extras = env.step(torch.zeros(env.num_envs, env.num_actions))
    assert done.all() and extras["time_outs"].all()  # time-outs: bootstrapped as before
    assert env.rewards.step_terms[:, col].tolist() == [50.0, 0.0]


def test_defaults_add_no_success_term_and_never_end_on_success():
    env = _env()
    assert "success" not in env.rewards.names
    _succeed_env0(env)
    _, _, done, _ = env.step(torch.zeros(env.num_envs, env.num_actions))
    assert not done.any()


def test_jump_down_success_hold_needs_the_landing_held():
    env = _env("task.success_hold_s=0.5")
    task = env.task
    steps = round(0.5 / env.dt)
    task.best_landed_steps[:] = torch.tensor([steps, steps - 1])
    assert task.success(env).tolist() == [True, False]
    task.best_landed_steps[:] = 0
    task.landed_steps[:] = 0
    task.landed_upright = lambda e: torch.tensor([True, True])
    task.goal.trigger[:] = torch.tensor([True, False])  # the hold counts after the trigger
    for _ in range(steps):
        task.bookkeep(env)
    assert task.success(env).tolist() == [True, False]
