"""The ladder tasks' reward blocks are config data: ``--set`` reaches each term, the flat
weight keys of saved run configs are aliases, and the traverse pays its phases' declared
terms (edits of a phase's terms included)."""

from __future__ import annotations

import pytest

from sparsetrav.core.config import ConfigError, apply_overrides
from sparsetrav.tasks.brachiation.brachiate import Brachiate, BrachiateConfig
from sparsetrav.tasks.brachiation.jump_down import JumpDownConfig
from sparsetrav.tasks.brachiation.jump_up import JumpUp, JumpUpConfig
from sparsetrav.tasks.brachiation.traverse import Traverse, TraverseConfig


def weights(task) -> dict[str, float]:
    return {t.name: t.weight for t in task.reward_terms()}


def test_flat_weight_keys_set_the_declared_terms():
    cfg = apply_overrides(JumpUpConfig(), ["fall=-100", "progress=1", "hand_tracking=0"])
    w = weights(JumpUp(cfg))
    assert w["fall"] == -100.0 and w["hand_tracking"] == 0.0
    assert w["progress_hand_l"] == w["progress_hand_r"] == w["progress_torso"] == 1.0
    down = apply_overrides(JumpDownConfig(), ["out_of_bounds_penalty=-5"])
    assert down.rewards["out_of_bounds"].weight == -5.0


def test_brachiate_hand_progress_picks_among_the_declared_terms():
    each = list(weights(Brachiate(BrachiateConfig())))
    trailing = list(weights(Brachiate(BrachiateConfig(hand_progress="trailing"))))
    assert each == ["goal_tracking", "progress_base", "progress_hand_l", "progress_hand_r",
                    "stagnation", "fall", "success"]
    assert trailing == ["goal_tracking", "progress_base", "progress_hand_trailing",
                        "stagnation", "fall", "success"]


def test_unknown_term_names_the_tasks_terms():
    with pytest.raises(ConfigError, match=r"one of hand_tracking, torso_tracking, .*, fall"):
        apply_overrides(JumpUpConfig(), ["rewards.hang.weight=0"], prefix="task.")


def test_traverse_pays_its_phases_edited_terms():
    cfg = apply_overrides(TraverseConfig(lidar=False), ["jump_up.rewards.fall.weight=0",
                                                        "brachiate.progress=1"])
    task = Traverse(cfg)
    w = weights(task)
    assert w["jump_up_fall"] == 0.0 and w["jump_down_fall"] == -200.0
    assert w["brachiate_progress_base"] == 1.0 and "brachiate_progress_hand_trailing" not in w
    forfeited = [t.name for t in task.reward_terms() if t.forfeit_on_failure]
    assert "jump_up_progress_torso" in forfeited and "brachiate_progress_base" in forfeited
