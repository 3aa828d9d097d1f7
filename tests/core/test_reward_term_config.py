"""Reward terms as config data: ``--set`` reaches a term's weight, flags and params, an
unknown term fails naming the task's terms, retired flat keys are aliases, and the terms
build into the manager's (weight 0 drops one)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import ClassVar

import pytest
import torch

from sparsetrav.core.config import ConfigError, apply_overrides, dump_yaml
from sparsetrav.core.env.reward_terms import RewardTermConfig, build_terms, weight_aliases
from sparsetrav.core.env.rewards import RewardManager
from sparsetrav.core.env.term_env import TermEnv


def speed(env, scale: float = 1.0) -> torch.Tensor:
    return env.speed * scale


def fell(env) -> torch.Tensor:
    return env.task.fallen.double()


def toy_rewards() -> dict[str, RewardTermConfig]:
    return {"speed": RewardTermConfig(speed, 2.0, params={"scale": 1.0}),
            "fall": RewardTermConfig(fell, -10.0, dt_scaled=False)}


@dataclass(frozen=True)
class ToyConfig:
    override_aliases: ClassVar[dict[str, tuple[str, ...]]] = weight_aliases(
        toy_rewards(), both=("speed", "fall"))
    rewards: dict[str, RewardTermConfig] = field(default_factory=toy_rewards)


@dataclass(frozen=True)
class Outer:
    inner: ToyConfig = field(default_factory=ToyConfig)


class ToyEnv:
    def __init__(self) -> None:
        self.speed = torch.tensor([1.0, 3.0], dtype=torch.float64)
        self.task = type("Task", (), {"fallen": torch.tensor([False, True])})()


def test_set_reaches_weight_flags_and_params():
    cfg = apply_overrides(ToyConfig(), ["rewards.speed.weight=0.5",
                                        "rewards.fall.dt_scaled=true",
                                        "rewards.speed.params.scale=3"])
    assert cfg.rewards["speed"].weight == 0.5 and cfg.rewards["speed"].params == {"scale": 3}
    assert cfg.rewards["fall"].dt_scaled is True
    assert list(cfg.rewards) == ["speed", "fall"]  # order kept
    assert ToyConfig().rewards["speed"].weight == 2.0  # the input is not mutated
    assert apply_overrides(ToyConfig(), ["rewards.fall=-3"]).rewards["fall"].weight == -3.0
    nested = apply_overrides(Outer(), ["inner.rewards.fall.weight=0"])
    assert nested.inner.rewards["fall"].weight == 0.0


def test_unknown_term_fails_in_one_line_listing_the_terms():
    with pytest.raises(ConfigError) as err:
        apply_overrides(ToyConfig(), ["rewards.fal.weight=0"], prefix="task.")
    text = str(err.value)
    assert "\n" not in text and "task.rewards.fal" in text
    assert "one of speed, fall" in text and "did you mean 'fall'" in text
    with pytest.raises(ConfigError, match=r"rewards\.speed\.wieght"):
        apply_overrides(ToyConfig(), ["rewards.speed.wieght=0"])
    with pytest.raises(ConfigError, match="not by --set"):
        apply_overrides(ToyConfig(), ["rewards.speed.func=abs"])
    with pytest.raises(ConfigError, match="weight"):
        apply_overrides(ToyConfig(), ["rewards.speed.weight=.nan"])


def test_flat_keys_are_aliases_of_the_term_weights():
    cfg = apply_overrides(ToyConfig(), ["fall=-1", "both=7", "speed=4"])
    assert (cfg.rewards["speed"].weight, cfg.rewards["fall"].weight) == (4.0, 7.0)
    assert apply_overrides(Outer(), ["inner.fall=-2"]).inner.rewards["fall"].weight == -2.0


def test_terms_build_with_params_and_weight_zero_drops_one():
    cfg = apply_overrides(ToyConfig(), ["rewards.speed.params.scale=2", "rewards.fall=0"])
    terms = build_terms(cfg.rewards, prefix="toy_")
    assert [t.name for t in terms] == ["toy_speed", "toy_fall"]
    manager = RewardManager(terms, 2, dt=0.5)
    assert manager.names == ["toy_speed"]
    torch.testing.assert_close(manager.compute(ToyEnv()),
                               torch.tensor([2.0, 6.0], dtype=torch.float32))


def test_term_env_view_swaps_only_the_task():
    env = ToyEnv()
    for f in dataclasses.fields(TermEnv):
        if not hasattr(env, f.name):
            setattr(env, f.name, object())
    view = TermEnv.of(env)
    assert view.task is env.task and view.base_pos is env.base_pos
    block = type("Block", (), {"fallen": torch.tensor([True, True])})()
    phase = view.term_env(block)
    assert phase.task is block and phase.backend is view.backend and view.task is env.task
    assert fell(phase).tolist() == [1.0, 1.0] and view.term_env() is view


def test_a_config_with_terms_dumps_as_yaml():
    text = dump_yaml(ToyConfig())
    assert "test_reward_term_config:speed" in text  # module:qualname, for reading
    assert "weight: -10.0" in text
