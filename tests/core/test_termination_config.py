"""Terminations as config data: ``--set`` reaches a termination's params and drops one
(``=false``), an unknown name fails in one line listing the task's terminations, the
retired threshold keys are aliases, a ``time_out`` entry is kept apart from the failures,
and every task declares its terminations under the names (and in the order) it logs."""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest
import torch

from sparsetrav.core.config import ConfigError, apply_overrides
from sparsetrav.core.env.terminations import TerminationTermConfig, evaluate_terminations
from sparsetrav.tasks.brachiation.brachiate import BrachiateConfig
from sparsetrav.tasks.brachiation.jump_down import JumpDownConfig
from sparsetrav.tasks.brachiation.jump_up import JumpUpConfig
from sparsetrav.tasks.brachiation.traverse import TraverseConfig
from sparsetrav.tasks.ducking.ducking import DuckingConfig


def too_low(env, min_height: float = 0.3) -> torch.Tensor:
    return env.height < min_height


def late(env) -> torch.Tensor:
    return env.steps >= 3


def toy_terminations() -> dict[str, TerminationTermConfig]:
    return {"too_low": TerminationTermConfig(too_low, params={"min_height": 0.3}),
            "late": TerminationTermConfig(late, time_out=True)}


@dataclass(frozen=True)
class ToyConfig:
    terminations: dict[str, TerminationTermConfig] = field(default_factory=toy_terminations)


class ToyEnv:
    num_envs = 3
    height = torch.tensor([0.2, 0.4, 0.6], dtype=torch.float64)
    steps = torch.tensor([0, 3, 5])


def test_failures_and_time_outs_apart_in_order():
    terms = toy_terminations()
    assert {k: v.tolist() for k, v in evaluate_terminations(terms, ToyEnv()).items()} == {
        "too_low": [True, False, False]}
    assert list(evaluate_terminations(terms, ToyEnv(), time_out=True)) == ["late"]


def test_set_reaches_params_and_drops():
    cfg = apply_overrides(ToyConfig(), ["terminations.too_low.params.min_height=0.5",
                                        "terminations.late=false"])
    assert cfg.terminations["too_low"].params == {"min_height": 0.5}
    assert evaluate_terminations(cfg.terminations, ToyEnv())["too_low"].tolist() == [
        True, True, False]
    assert evaluate_terminations(cfg.terminations, ToyEnv(), time_out=True) == {}
    assert ToyConfig().terminations["late"].enabled  # the input is not mutated


def test_unknown_name_is_one_line_listing_them():
    with pytest.raises(ConfigError) as info:
        apply_overrides(DuckingConfig(), ["terminations.torso_tilted.params.max_tilt=1"],
                        prefix="task.")
    text = str(info.value)
    assert "\n" not in text and "task.terminations.torso_tilted" in text
    assert "base_too_low, torso_tilt" in text and "did you mean 'torso_tilt'" in text


def test_a_termination_returns_bool_per_env():
    bad = {"x": TerminationTermConfig(lambda env: env.height)}
    with pytest.raises(ValueError, match=r"termination 'x' returned torch\.float64"):
        evaluate_terminations(bad, ToyEnv())
    with pytest.raises(ValueError, match="func=1"):
        TerminationTermConfig(1)


def test_ducking_threshold_keys_are_aliases():
    cfg = apply_overrides(DuckingConfig(), ["max_tilt=0.8", "min_base_height=0.25"])
    assert cfg.terminations["torso_tilt"].params == {"max_tilt": 0.8}
    assert cfg.terminations["base_too_low"].params == {"min_height": 0.25}


@pytest.mark.parametrize("config,names", [
    (DuckingConfig, ["base_too_low", "torso_tilt"]),
    (JumpUpConfig, ["fell"]),
    (BrachiateConfig, ["fell", "stagnation"]),
    (JumpDownConfig, ["fell", "out_of_bounds"]),
    (TraverseConfig, ["fell", "stagnation", "out_of_bounds"]),
])
def test_tasks_declare_their_terminations(config, names):
    terms = config(lidar=False).terminations
    assert list(terms) == names
    assert not any(t.time_out for t in terms.values())

