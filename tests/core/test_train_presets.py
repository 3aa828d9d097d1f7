"""The training presets of issue #20 (configs/train/<task>.yaml): each loads as its task's
TrainConfig with the new machinery on, and builds an env that steps."""

from __future__ import annotations

import pathlib

import pytest
import torch

from sparsetrav.core.config import ConfigError
from sparsetrav.core.env.factory import make_env
from sparsetrav.core.learn.exploration import ALGORITHM
from sparsetrav.core.learn.train_config import load_train_config

PRESETS = pathlib.Path(__file__).resolve().parents[2] / "configs" / "train"
TASKS = ("jump_up", "brachiate", "jump_down", "ducking")


@pytest.mark.parametrize("task", TASKS)
def test_each_preset_turns_the_machinery_on(task):
    cfg = load_train_config(PRESETS / f"{task}.yaml", task)
    rl = cfg.rsl_rl()
    assert rl["algorithm"]["class_name"] == ALGORITHM
    assert "critic_state" in rl["obs_groups"]["critic"]
    assert rl["obs_groups"]["actor"] == ["proprio", "command", "privileged"]
    env = make_env(task, 2, [*cfg.env_overrides_for_make_env(), "task.terrain_variants=8"])
    tc, ec = env.task.config, env.env_cfg
    assert tc.end_on_success and tc.rewards["success"].weight > 0 and "success" in env.rewards.names
    assert ec.curriculum.rule == "windowed" and ec.critic_state
    levels = getattr(tc, "terrain_levels", getattr(tc, "curriculum_levels", 0))
    assert levels >= 8
    obs, _, _, _ = env.step(torch.zeros(2, env.num_actions))
    assert "critic_state" in obs.keys()  # noqa: SIM118 - TensorDict membership


def test_a_preset_of_another_task_is_refused():
    with pytest.raises(ConfigError, match="jump_up"):
        load_train_config(PRESETS / "jump_up.yaml", "brachiate")
