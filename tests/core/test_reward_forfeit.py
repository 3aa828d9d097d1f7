"""Forfeit on failure: terms marked ``forfeit_on_failure`` are handed back by an episode
that ends in a failure, and only by it (hand-computed sums)."""

from types import SimpleNamespace

import pytest
import torch

from sparsetrav.core.env.rewards import RewardManager, RewardTerm

DT = 0.02


def _manager():
    progress = torch.tensor([2.0, 1.0, 3.0])  # events per step, 3 envs
    alive = torch.tensor([1.0, 1.0, 1.0])
    terms = [RewardTerm("progress", lambda env: progress, 3.0, dt_scaled=False,
                        forfeit_on_failure=True),
             RewardTerm("alive", lambda env: alive, 10.0),
             RewardTerm("fall", lambda env: env.fell, -200.0, dt_scaled=False)]
    return RewardManager(terms, num_envs=3, dt=DT)


def test_failed_episode_hands_back_its_progress_and_nothing_else():
    m = _manager()
    env = SimpleNamespace(fell=torch.zeros(3))
    no = torch.zeros(3, dtype=torch.bool)
    for _ in range(4):  # 4 steps alive: progress 3 * (2, 1, 3) per step
        m.compute(env, no)
    env.fell = torch.tensor([1.0, 0.0, 0.0])
    reward = m.compute(env, torch.tensor([True, False, False]))
    assert m.names == ["progress", "alive", "fall", "forfeit"]
    # env 0 earned 5 steps × 6 of progress (this step included) and loses all of it.
    assert m.step_terms[0, 3].item() == pytest.approx(-30.0)
    assert reward[0].item() == pytest.approx(6.0 + 10 * DT - 200.0 - 30.0)
    # Over the episode the failed env keeps only its rate terms and the fall.
    assert m.episode_sums[0].sum().item() == pytest.approx(5 * 10 * DT - 200.0)
    # Envs still running are not touched.
    assert m.step_terms[1:, 3].abs().max().item() == 0.0
    assert m.episode_sums[2, 0].item() == pytest.approx(5 * 9.0)


def test_forfeit_starts_from_zero_after_a_reset():
    m = _manager()
    env = SimpleNamespace(fell=torch.zeros(3))
    m.compute(env, torch.zeros(3, dtype=torch.bool))
    m.pop_episode_logs(torch.tensor([0]), torch.full((3,), DT))
    m.compute(env, torch.tensor([True, False, False]))
    assert m.step_terms[0, 3].item() == pytest.approx(-6.0)  # this step's only


def test_no_forfeit_column_without_marked_terms_and_the_name_is_reserved():
    m = RewardManager([RewardTerm("alive", lambda env: torch.ones(2), 1.0)], 2, DT)
    assert m.names == ["alive"]
    with pytest.raises(ValueError, match="forfeit"):
        RewardManager([RewardTerm("forfeit", lambda env: torch.ones(2), 1.0)], 2, DT)
