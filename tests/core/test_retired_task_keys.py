"""Keys of saved runs that moved into a task's declared terms still set them:
``success_bonus`` (the ``success`` reward term's weight), the ladder tasks' ``fall_height``
and brachiate's ``stagnation_s`` (their terminations' params); every saved run and
committed checkpoint config still builds its task config."""

from __future__ import annotations

import pathlib

import pytest

from sparsetrav.core.config import apply_overrides, load_yaml
from sparsetrav.core.env.factory import split_overrides
from sparsetrav.core.learn.train_config import TrainConfig
from sparsetrav.core.plugins import get_registry

ROOT = pathlib.Path(__file__).resolve().parents[2]
SAVED = sorted([*ROOT.glob("runs/*/config.yaml"), *ROOT.glob("checkpoints/*/config.yaml"),
                *ROOT.glob("configs/train/*.yaml")])


def _config(task: str, overrides: list[str]):
    return apply_overrides(get_registry().get("task", task).default_config(), overrides)


@pytest.mark.parametrize("task", ["ducking", "jump_up", "brachiate", "jump_down", "traverse"])
def test_success_bonus_is_the_success_terms_weight(task):
    cfg = _config(task, ["success_bonus=400"])
    assert cfg.rewards["success"].weight == 400.0
    assert list(cfg.rewards)[-1] == "success"  # paid and logged last, as before
    assert _config(task, []).rewards["success"].weight == 0.0  # no term by default


def test_ladder_thresholds_are_termination_params():
    cfg = _config("brachiate", ["fall_height=0.3", "stagnation_s=5"])
    assert cfg.terminations["fell"].params == {"height": 0.3}
    assert cfg.terminations["stagnation"].params == {"seconds": 5}
    for task in ("jump_up", "jump_down", "traverse"):
        assert _config(task, ["fall_height=0.4"]).terminations["fell"].params["height"] == 0.4
    trav = _config("traverse", ["brachiate.stagnation_s=4", "jump_up.fall_height=0.5"])
    assert trav.brachiate.terminations["stagnation"].params["seconds"] == 4
    assert trav.jump_up.terminations["fell"].params["height"] == 0.5
    with pytest.raises(ValueError, match="height"):
        _config("jump_up", ["fall_height=0"])


@pytest.mark.parametrize("path", SAVED, ids=lambda p: str(p.relative_to(ROOT)))
def test_saved_run_configs_still_build_their_task_config(path):
    run = load_yaml(TrainConfig, path)
    task_over, _ = split_overrides(run.env_overrides_for_make_env())
    cfg = _config(run.task, task_over)
    bonus = [o for o in run.task_overrides if o.startswith("success_bonus=")]
    if bonus:
        assert cfg.rewards["success"].weight == float(bonus[-1].split("=")[1])
