"""A task's success rule is config data: the default rule is no success, each task names
its rule in its config's ``success``, a rule returns (N,) bool, and a replaced rule is the
one the env pays and ends episodes by."""

from __future__ import annotations

import pytest
import torch

from sparsetrav.core.env.success import SuccessConfig, evaluate_success, never
from sparsetrav.core.env.task import TaskConfig
from sparsetrav.tasks.brachiation import success as ladder
from sparsetrav.tasks.brachiation.brachiate import BrachiateConfig
from sparsetrav.tasks.brachiation.jump_down import JumpDownConfig
from sparsetrav.tasks.brachiation.jump_up import JumpUpConfig
from sparsetrav.tasks.brachiation.traverse import TraverseConfig
from sparsetrav.tasks.ducking.ducking import DuckingConfig
from sparsetrav.tasks.ducking.success import reached_untouched


class ToyEnv:
    num_envs = 2
    height = torch.tensor([0.2, 0.6], dtype=torch.float64)


def test_default_is_never_and_rules_return_bool():
    assert TaskConfig().success.func is never
    assert evaluate_success(TaskConfig().success, ToyEnv()).tolist() == [False, False]
    high = SuccessConfig(lambda env, above: env.height > above, params={"above": 0.5})
    assert evaluate_success(high, ToyEnv()).tolist() == [False, True]
    with pytest.raises(ValueError, match=r"returned torch\.float64"):
        evaluate_success(SuccessConfig(lambda env: env.height), ToyEnv())
    with pytest.raises(ValueError, match="func=1"):
        SuccessConfig(1)


@pytest.mark.parametrize("config,func", [
    (DuckingConfig, reached_untouched), (JumpUpConfig, ladder.hang_held),
    (BrachiateConfig, ladder.goal_reached), (JumpDownConfig, ladder.landed),
    (TraverseConfig, ladder.traverse_landed)])
def test_tasks_declare_their_rule(config, func):
    assert config(lidar=False).success.func is func


def _always(env) -> torch.Tensor:
    return torch.ones(env.num_envs, dtype=torch.bool)


def test_a_replaced_rule_is_paid_and_ends_the_episode():
    from sparsetrav.core.config import apply_overrides
    from sparsetrav.core.env import EnvConfig, SparsetravEnv
    from sparsetrav.core.env.randomization import DomainRandomizationConfig
    from sparsetrav.tasks.ducking.ducking import DuckingTask

    cfg = apply_overrides(DuckingConfig(lidar=False, terrain_variants=2, curriculum_levels=1,
                                        success=SuccessConfig(_always), end_on_success=True),
                          ["success_bonus=50"])
    env = SparsetravEnv(DuckingTask(cfg), EnvConfig(
        num_envs=2, randomization=DomainRandomizationConfig(enabled=False)))
    _, _, done, extras = env.step(torch.zeros(2, env.num_actions))
    assert done.all() and not extras["time_outs"].any()
    assert env.rewards.step_terms[:, env.rewards.names.index("success")].tolist() == [50.0, 50.0]
    assert float(extras["log"]["Episode/success"]) == 1.0
