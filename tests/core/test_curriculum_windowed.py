"""The windowed curriculum rule: each env's success rate over its last ``window`` episodes
promotes above ``promote_above`` and demotes below ``demote_below`` by ``level_step``; the
step rule stays the default."""

from __future__ import annotations

import pytest
import torch

from sparsetrav.core.env.curriculum import CurriculumConfig, LevelCurriculum

CFG = CurriculumConfig(rule="windowed", initial_level=0.5, window=4, promote_above=0.7,
                       demote_below=0.3, level_step=0.1)
# Per env, one episode outcome pattern repeated: 3 of 4 succeed (0.75: promote every 4th
# episode), 1 of 4 (0.25: demote every 4th), 1 of 2 (0.5: never moves).
PATTERNS = ([1, 1, 1, 0], [1, 0, 0, 0], [1, 0])


def _run(cfg: CurriculumConfig, episodes: int) -> LevelCurriculum:
    cur = LevelCurriculum(cfg, len(PATTERNS))
    ids = torch.arange(len(PATTERNS))
    for k in range(episodes):
        success = torch.tensor([bool(p[k % len(p)]) for p in PATTERNS])
        cur.update(ids, success, ~success)
    return cur


def test_levels_end_where_the_closed_form_puts_them():
    # 12 episodes: 3 full windows each for the first two envs.
    cur = _run(CFG, 12)
    assert cur.levels.tolist() == pytest.approx([0.5 + 3 * 0.1, 0.5 - 3 * 0.1, 0.5])
    # 11 episodes: the third window is one short, so only 2 moves.
    assert _run(CFG, 11).levels.tolist() == pytest.approx([0.7, 0.3, 0.5])
    # Levels stay in [0, 1]: 40 episodes would move 10 steps.
    assert _run(CFG, 40).levels.tolist() == pytest.approx([1.0, 0.0, 0.5])


def test_a_move_empties_the_window():
    cur = LevelCurriculum(CFG, 1)
    one = torch.tensor([0])
    for _ in range(4):
        cur.update(one, torch.tensor([True]), torch.tensor([False]))
    assert cur.levels.item() == pytest.approx(0.6) and cur.count.item() == 0
    # Three failures after the promotion fill no window: no demotion yet.
    for _ in range(3):
        cur.update(one, torch.tensor([False]), torch.tensor([True]))
    assert cur.levels.item() == pytest.approx(0.6)
    cur.update(one, torch.tensor([False]), torch.tensor([True]))
    assert cur.levels.item() == pytest.approx(0.5)


def test_only_the_finished_envs_count_an_episode():
    cur = LevelCurriculum(CFG, 3)
    for _ in range(4):
        cur.update(torch.tensor([1]), torch.tensor([True]), torch.tensor([False]))
    assert cur.levels.tolist() == pytest.approx([0.5, 0.6, 0.5])
    assert cur.count.tolist() == [0, 0, 0]


def test_the_step_rule_is_the_default_and_unchanged():
    cfg = CurriculumConfig(initial_level=0.5)
    assert cfg.rule == "step"
    cur = _run(cfg, 4)
    # +0.1 per success, -0.05 per failure: 3/4 -> +0.25, 1/4 -> -0.05, 2 + 2 -> +0.1.
    assert cur.levels.tolist() == pytest.approx([0.75, 0.45, 0.6])


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="rule"):
        CurriculumConfig(rule="staircase")
    with pytest.raises(ValueError, match="demote_below"):
        CurriculumConfig(rule="windowed", promote_above=0.2, demote_below=0.5)
    with pytest.raises(ValueError, match="window"):
        CurriculumConfig(rule="windowed", window=0)
