"""Ducking's terminations are its config's: a dropped one is neither evaluated nor a fall,
a moved threshold moves the fall, a ``time_out`` entry cuts the episode (bootstrapped)."""

from __future__ import annotations

import math

import torch

from sparsetrav.core.config import apply_overrides
from sparsetrav.core.env.terminations import TerminationTermConfig
from sparsetrav.tasks.ducking.ducking import DuckingConfig

F64 = torch.float64


def _tilt(env, angle: float) -> None:
    qpos, qvel = env.backend.qpos.clone(), torch.zeros_like(env.backend.qvel)
    qpos[:, 3:7] = torch.tensor([math.cos(angle / 2), math.sin(angle / 2), 0.0, 0.0], dtype=F64)
    env.backend.set_state(None, qpos, qvel)


def test_dropped_and_moved_terminations(make_ducking_env):
    drop = apply_overrides(DuckingConfig(), ["terminations.torso_tilt=false"]).terminations
    env = make_ducking_env(num_envs=2, randomize=False, terminations=drop)
    _tilt(env, 1.2)
    fails = env.task.failures(env)
    assert list(fails) == ["base_too_low"] and not env.task.fell.any()
    moved = apply_overrides(DuckingConfig(), ["max_tilt=1.3"]).terminations
    env = make_ducking_env(num_envs=2, randomize=False, terminations=moved)
    _tilt(env, 1.2)
    assert not env.task.failures(env)["torso_tilt"].any()
    _tilt(env, 1.4)
    assert env.task.failures(env)["torso_tilt"].all() and env.task.fell.all()


def _always(env) -> torch.Tensor:
    return torch.ones(env.num_envs, dtype=torch.bool)


def test_a_time_out_termination_cuts_the_episode(make_ducking_env):
    terms = {**DuckingConfig().terminations,
             "cut": TerminationTermConfig(_always, time_out=True)}
    env = make_ducking_env(num_envs=2, randomize=False, terminations=terms)
    _, _, done, extras = env.step(torch.zeros(2, env.num_actions))
    assert done.all() and extras["time_outs"].all()
    keys = [k for k in extras["log"] if k.startswith("Episode_Termination/")]
    assert keys == [f"Episode_Termination/{n}" for n in
                    ("base_too_low", "torso_tilt", "diverged", "cut", "time_out")]
    assert float(extras["log"]["Episode_Termination/cut"]) == 1.0
    assert float(extras["log"]["Episode_Termination/time_out"]) == 1.0
