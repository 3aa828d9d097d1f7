"""The free-lunch switches of issue #20, each off by default: jump-up progress only with
the feet free for a while, jump-down landing terms only with no hook loaded, brachiation hand
progress of the trailing hook and progress only while both hooks hold a bar."""

from __future__ import annotations

import torch

from sparsetrav.core.env.reward_terms import term_fn
from sparsetrav.tasks.brachiation.brachiate import Brachiate, BrachiateConfig
from sparsetrav.tasks.brachiation.jump_down import JumpDown, JumpDownConfig
from sparsetrav.tasks.brachiation.jump_up import JumpUp, JumpUpConfig


def paid(env, name: str) -> torch.Tensor:
    """(N,) unweighted value of the task's declared reward term ``name``."""
    return term_fn(env.task.config.rewards[name])(env)


PROGRESS = ("progress_hand_l", "progress_hand_r", "progress_torso")


def _progress_paid(env, steps: int) -> tuple[float, float]:
    """Progress paid in ``steps`` zero-action steps: in all, and by envs with a foot down."""
    cols = [env.rewards.names.index(n) for n in PROGRESS]
    paid = on_floor = 0.0
    for _ in range(steps):
        env.step(torch.zeros(env.num_envs, env.num_actions))
        per_env = env.rewards.step_terms[:, cols].sum(dim=1)
        paid += float(per_env.sum())
        on_floor += float((per_env * env.task.contacts.foot_contact.any(dim=1)).sum())
    return paid, on_floor


def test_jump_up_zero_action_collects_the_arm_raise_only_without_the_switch(make_env):
    # Zero action raises the arms to the nominal pose: the hooks close on the bar.
    _, on_floor = _progress_paid(make_env(JumpUp, JumpUpConfig), 15)
    assert on_floor > 10.0
    # The swing lifts both feet for one step (a 20-ms hop): 0.1 s in a row is no hop.
    free = make_env(JumpUp, JumpUpConfig, progress_feet_free_s=0.1)
    assert _progress_paid(free, 15) == (0.0, 0.0)


def test_jump_down_landing_terms_need_every_hook_unloaded(make_env):
    env = make_env(JumpDown, JumpDownConfig, landing_hooks_free=True)
    task = env.task
    task.released[:] = True
    task.contacts.hand_load = torch.tensor([[0.0, 480.0], [0.0, 0.5]], dtype=torch.float64)
    assert task.landing_paid().tolist() == [False, True]
    assert paid(env, "root_height")[0] == 0.0 and paid(env, "root_height")[1] >= 0.0
    plain = make_env(JumpDown, JumpDownConfig)
    plain.task.released[:] = True
    plain.task.contacts.hand_load = task.contacts.hand_load
    assert plain.task.landing_paid().tolist() == [True, True]


def test_brachiate_trailing_progress_pays_the_farther_hook_only(make_env):
    env = make_env(Brachiate, BrachiateConfig, hand_progress="trailing")
    task = env.task
    names = env.rewards.names
    assert "progress_hand_trailing" in names and "progress_hand_l" not in names
    hooks = task.hook_to_goal_bar(env)
    tracked = task.tracked_distance(env)
    assert torch.equal(tracked[:, 1], hooks.max(dim=1).values)
    assert torch.equal(tracked[:, 2], hooks.min(dim=1).values)
    # The leading hook seated on the goal bar pays nothing; the trailing one's approach does.
    task.progress.reset(torch.arange(2), torch.tensor([[1.0, 0.30, 0.30]] * 2))
    task.progress.update(torch.tensor([[1.0, 0.30, 0.0], [1.0, 0.20, 0.0]]))
    assert paid(env, "progress_hand_trailing").tolist() == [0.0, 5.0]


def test_brachiate_progress_with_both_hooks_waits_for_the_swing_to_end_on_a_bar(make_env):
    env = make_env(Brachiate, BrachiateConfig, progress_both_hooks=True)
    task = env.task
    task.progress.reset(torch.arange(2), torch.tensor([[1.0, 0.3, 0.3]] * 2))
    closer = torch.tensor([[0.9, 0.2, 0.2]] * 2)
    task.tracked_distance = lambda e: closer
    task.contacts.hand_at_bar = torch.tensor([[True, False], [True, True]])
    task.bookkeep(env)
    assert task.progress.events.sum(dim=1).tolist() == [0.0, 15.0]
