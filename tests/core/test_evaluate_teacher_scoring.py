"""Teacher first-episode scoring: the suite's Up / Brach / Down / ducking rules on scripted
traces, and one termination kind per episode."""

from types import SimpleNamespace

import pytest
import torch

from sparsetrav.core.evaluate.teacher_scoring import FirstEpisodeRecorder
from sparsetrav.tasks.brachiation.scoring import DOWN_HOLD_S, UP_HOLD_S

DT = 0.02
N = 2


class FakeTask:
    def __init__(self, name):
        self.name = name
        self.contacts = SimpleNamespace(hanging=torch.zeros(N, dtype=torch.bool))
        self.reached = torch.zeros(N, dtype=torch.bool)
        self.touched = torch.zeros(N, dtype=torch.bool)
        self.goal = SimpleNamespace(trigger=torch.zeros(N, dtype=torch.bool))
        self.landed = torch.zeros(N, dtype=torch.bool)
        self.fails = {"fell": torch.zeros(N, dtype=torch.bool),
                      "stagnation": torch.zeros(N, dtype=torch.bool)}

    def landed_upright(self, env):
        return self.landed

    def failures(self, env):
        return self.fails

    def success(self, env):
        return torch.ones(N, dtype=torch.bool)


def _env(name):
    return SimpleNamespace(task=FakeTask(name), num_envs=N, dt=DT, max_episode_length=1000,
                           episode_length_buf=torch.zeros(N, dtype=torch.long),
                           terminated=torch.zeros(N, dtype=torch.bool))


def _step(env, rec, active=None):
    """One control step in the env's order: post_physics (record), failures, success."""
    active = torch.ones(N, dtype=torch.bool) if active is None else active
    env.episode_length_buf += 1
    rec.record(env, active)
    fails = env.task.failures(env)
    env.terminated = fails["fell"] | fails["stagnation"]
    env.task.success(env)


def test_up_needs_the_suite_hang_time_in_a_row():
    env = _env("jump_up")
    rec = FirstEpisodeRecorder(env)
    need = round(UP_HOLD_S / DT)
    env.task.contacts.hanging = torch.tensor([True, True])
    for i in range(need):
        if i == need // 2:  # env 1 lets go once: its streak restarts
            env.task.contacts.hanging = torch.tensor([True, False])
        _step(env, rec)
        env.task.contacts.hanging = torch.tensor([True, True])
    assert rec.scorer.success().tolist() == [True, False]


def test_brach_latches_and_a_later_fall_does_not_undo_it():
    env = _env("brachiate")
    rec = FirstEpisodeRecorder(env)
    env.task.reached = torch.tensor([True, False])
    _step(env, rec)
    env.task.fails["fell"] = torch.tensor([True, False])
    _step(env, rec)
    summary = rec.summary()
    assert summary["episodes"] == 1 and summary["successes"] == 1
    assert summary["env_successes"] == 0  # the env's own success needs no failure at the end
    assert summary["terminations"]["fell"] == 1


def test_down_counts_only_after_the_trigger():
    env = _env("jump_down")
    rec = FirstEpisodeRecorder(env)
    need = round(DOWN_HOLD_S / DT)
    env.task.landed = torch.tensor([True, True])
    env.task.goal.trigger = torch.tensor([True, False])  # env 1 never got the trigger
    for _ in range(need):
        _step(env, rec)
    assert rec.scorer.success().tolist() == [True, False]


def test_ducking_is_reached_without_touching():
    env = _env("ducking")
    rec = FirstEpisodeRecorder(env)
    env.task.reached = torch.tensor([True, True])
    env.task.touched = torch.tensor([False, True])
    _step(env, rec)
    assert rec.scorer.success().tolist() == [True, False]


def test_each_episode_ends_in_one_kind_first_failure_first_and_only_once():
    env = _env("brachiate")
    rec = FirstEpisodeRecorder(env)
    env.task.fails = {"fell": torch.tensor([True, False]),
                      "stagnation": torch.tensor([True, False])}
    _step(env, rec)
    # The first episode of env 0 is over: later steps of its next episode are not counted.
    env.task.fails = {"fell": torch.zeros(N, dtype=torch.bool),
                      "stagnation": torch.tensor([True, False])}
    env.episode_length_buf[:] = env.max_episode_length - 1
    _step(env, rec, active=torch.tensor([False, True]))
    summary = rec.summary()
    assert summary["terminations"] == {"fell": 1, "stagnation": 0, "diverged": 0,
                                       "time_out": 1}
    assert summary["episodes"] == 2


def test_a_task_without_a_rule_is_refused_by_name():
    with pytest.raises(ValueError, match="'traverse' has no teacher success rule"):
        FirstEpisodeRecorder(_env("traverse"))


def test_an_episode_ended_by_its_success_counts_as_ended_and_succeeded():
    env = _env("jump_down")
    env.task.config = SimpleNamespace(end_on_success=True)
    wins = torch.zeros(N, dtype=torch.bool)
    env.task.success = lambda e: wins  # before the recorder, which wraps it
    rec = FirstEpisodeRecorder(env)
    need = round(DOWN_HOLD_S / DT)
    env.task.landed = torch.tensor([True, False])
    env.task.goal.trigger = torch.tensor([True, True])
    for i in range(need):
        wins = torch.tensor([i == need - 1, False])  # env 0's episode ends on this success
        _step(env, rec)
    summary = rec.summary()
    assert summary["episodes"] == 1 and summary["successes"] == 1
    assert summary["env_successes"] == 1
    assert summary["terminations"]["success"] == 1 and summary["terminations"]["time_out"] == 0
