"""The centerline head's target: the bar closest to the lidar, in the base frame."""

from __future__ import annotations

import torch

from sparsetrav.core.env.reward_terms import term_fn
from sparsetrav.tasks.brachiation.brachiate import Brachiate, BrachiateConfig


def paid(env, name: str) -> torch.Tensor:
    """(N,) unweighted value of the task's declared reward term ``name``."""
    return term_fn(env.task.config.rewards[name])(env)


def test_hanging_robot_targets_the_bar_it_hangs_from(make_env):
    env = make_env(Brachiate, BrachiateConfig, num_envs=2)
    aux = env.get_observations()["aux"]
    assert aux.shape == (2, 6)
    ladder = env.task.ladder
    hang_bar = ladder.of_env("centres")[:, 0]  # brachiate hangs from the first bar
    # Upright hang: base frame ~ world frame, so the target is the bar minus the base.
    expected = hang_bar - env.base_pos
    assert torch.allclose(aux[:, :3].double(), expected, atol=0.05)
    axis = aux[:, 3:]
    assert torch.allclose(axis.norm(dim=1), torch.ones(2), atol=1e-5)
    assert (axis[:, 1].abs() > 0.99).all()  # bars run along the world (and base) y axis


def test_fall_costs_and_progress_pays_only_while_hooked(make_env):
    env = make_env(Brachiate, BrachiateConfig, num_envs=2)
    task = env.task
    terms = {t.name: t for t in task.reward_terms()}
    # Dropping off costs twice a stagnation (module docstring), per event, not per second.
    assert terms["fall"].weight == -400.0 and terms["stagnation"].weight == -200.0
    assert not terms["fall"].dt_scaled and not terms["stagnation"].dt_scaled
    assert paid(env, "fall").tolist() == [0.0, 0.0]  # hanging start
    # Drop env 1 to the floor, unhooked: it has fallen, and moving toward the goal in that
    # state pays no progress.
    qpos = env.backend.qpos.clone()
    qpos[1, 2] = 0.2
    env.backend.set_state(torch.tensor([1]), qpos[1:2])
    task.observe(env)
    assert paid(env, "fall").tolist() == [0.0, 1.0]
    before = task.progress.best[1].clone()
    qpos[1, 0] = task.goal.goal_xy[1, 0]  # right under the goal
    env.backend.set_state(torch.tensor([1]), qpos[1:2])
    task.observe(env)
    task.bookkeep(env)
    assert task.progress.events[1].sum().item() == 0.0
    assert torch.equal(task.progress.best[1], before)
