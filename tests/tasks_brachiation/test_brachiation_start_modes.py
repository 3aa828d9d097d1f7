"""Brachiation start modes: mid-ladder starts hang by both hooks from their bar, free of
penetration at placement, with the goal ahead; modes are drawn at their configured rates;
the default config starts exactly as before (bar 0)."""

from __future__ import annotations

import math

import pytest
import torch

from sparsetrav.core.config.overrides import apply_overrides
from sparsetrav.core.config.schema import ConfigError
from sparsetrav.core.env import DomainRandomizationConfig, EnvConfig, SparsetravEnv
from sparsetrav.tasks.brachiation.brachiate import Brachiate, BrachiateConfig
from sparsetrav.tasks.brachiation.hang_start import place_hang
from sparsetrav.tasks.brachiation.placement_check import min_contact_distance
from sparsetrav.tasks.brachiation.start_modes import START_MODES

MID = START_MODES.index("mid_ladder")


def _env(num_envs: int, dr: bool = False, **fields) -> SparsetravEnv:
    fields.setdefault("terrain_variants", 2)
    cfg = EnvConfig(num_envs=num_envs, seed=0, randomization=DomainRandomizationConfig(enabled=dr))
    return SparsetravEnv(Brachiate(BrachiateConfig(lidar=False, **fields)), cfg)


@pytest.fixture(scope="module")
def mid_env() -> SparsetravEnv:
    return _env(4, start_modes={"bar0": 0.0, "mid_ladder": 1.0})


def test_mid_ladder_starts_hang_by_both_hooks_from_their_bar(mid_env):
    env, task = mid_env, mid_env.task
    last = task.ladder.num_bars - 3
    bars = torch.arange(task.bar_starts.ok.shape[1])[None]
    wanted = (bars >= 1) & (bars <= last[:, None])
    assert torch.equal(task.bar_starts.ok, wanted), task.bar_starts.ok  # every bar settled
    env.curriculum.levels[:] = 1.0
    ids = torch.arange(env.num_envs)
    seen = set()
    for _ in range(4):
        task.reset(env, ids)
        variants, start = task.ladder.variant, task.start_bar
        assert (task.start_mode == MID).all()
        assert (start >= 1).all() and (start <= last[variants]).all()
        torch.testing.assert_close(env.backend.qpos, task.bar_starts.qpos[variants, start])
        for _ in range(5):
            env.step(torch.zeros(env.num_envs, env.num_actions))
        c = task.contacts
        assert c.hanging.all(), c.hand_force
        assert (c.hand_force[..., 2] < -50.0).all(), c.hand_force  # both hooks carry load
        assert (c.hand_bar == start[:, None]).all(), (c.hand_bar, start)
        assert (env.backend.xpos[:, env.ids.foot_bodies, 2] > 0.1).all()
        seen |= set(start.tolist())
    assert len(seen) >= 2


def test_mid_ladder_placements_are_free_of_penetration(mid_env):
    env, task = mid_env, mid_env.task
    pairs = torch.nonzero(task.bar_starts.ok)
    rows = torch.arange(env.num_envs)
    q_index = torch.as_tensor(env.backend.layout.qpos_index(env.pipeline.joints.names))
    for i in range(0, len(pairs), env.num_envs):
        chunk = pairs[i:i + env.num_envs]
        pick = chunk[rows % len(chunk)]
        task.ladder.assign(env, rows, pick[:, 0])
        joints = task.hang.qpos[pick[:, 0]][:, q_index]
        place_hang(env, task.ladder, rows, pick[:, 0], pick[:, 1], task.ref, joints)
        assert (min_contact_distance(env, rows) >= -1e-3).all()
    # The check sees penetration: the nominal pose has the soles inside each other.
    place_hang(env, task.ladder, rows, pick[:, 0], pick[:, 1], task.ref, task.nominal)
    assert (min_contact_distance(env, rows) < -5e-3).all()


def test_goal_lies_ahead_of_the_start_bar(mid_env):
    env, task = mid_env, mid_env.task
    ids = torch.arange(env.num_envs)
    for level in (0.0, 1.0):
        env.curriculum.levels[:] = level
        for _ in range(6):
            task.reset(env, ids)
            n = task.ladder.of_env("num_bars")
            start, goal = task.start_bar, task.goal.bar
            if level == 0.0:
                assert (goal == start + 1).all()
            assert (goal > start).all() and (goal <= n - 2).all(), (start, goal, n)
            centre = task.ladder.of_env("centres")[ids, goal, :2]
            torch.testing.assert_close(task.goal.goal_xy, centre)


def test_start_modes_are_drawn_at_their_configured_rates():
    env = _env(8, start_modes={"bar0": 3.0, "mid_ladder": 1.0})
    task, ids = env.task, torch.arange(8)
    env.curriculum.levels[:] = 1.0
    counts = torch.zeros(len(START_MODES))
    resets = 50
    for _ in range(resets):
        task.reset(env, ids)
        counts += torch.bincount(task.start_mode, minlength=len(START_MODES))
        assert (task.start_bar[task.start_mode == 0] == 0).all()
        assert (task.start_bar[task.start_mode == MID] >= 1).all()
    n, p = resets * 8, 0.25
    assert abs(counts[MID] - n * p) <= 4 * math.sqrt(n * p * (1 - p)), counts


def test_default_starts_are_unchanged():
    """qpos, qvel (DR on) and goals of three resets, as recorded before start modes existed."""
    env = _env(4, dr=True)
    task = env.task
    assert task.bar_starts is None and not task.draws_modes
    env.curriculum.levels[:] = torch.tensor([0.0, 0.3, 0.7, 1.0], dtype=torch.float64)
    goals = []
    for _ in range(3):
        task.reset(env, torch.arange(4))
        goals.append(task.goal.bar.tolist())
        assert (task.start_bar == 0).all()
    assert goals == [[1, 2, 5, 5], [1, 1, 4, 3], [1, 1, 4, 6]]
    assert float(env.backend.qpos.sum()) == pytest.approx(-12.545320628732275, rel=1e-12)
    assert float(env.backend.qvel.sum()) == pytest.approx(-1.1370185999421778, rel=1e-12)


def test_start_modes_config_keys_and_errors():
    cfg = apply_overrides(BrachiateConfig(), ["start_modes.mid_ladder=1"], prefix="task.")
    assert cfg.start_modes == {"bar0": 1.0, "mid_ladder": 1.0}
    cfg = apply_overrides(BrachiateConfig(), ["start_modes={mid_ladder: 0.5}"], prefix="task.")
    assert cfg.start_modes == {"mid_ladder": 0.5}
    with pytest.raises(ConfigError, match="straddel"):
        apply_overrides(BrachiateConfig(), ["start_modes.straddel=1"], prefix="task.")
    with pytest.raises(ValueError, match=r"start_modes\.bar0=-1"):
        BrachiateConfig(start_modes={"bar0": -1.0})
    with pytest.raises(ValueError, match="sum to 0"):
        BrachiateConfig(start_modes={"bar0": 0.0})
    with pytest.raises(ValueError, match="unknown mode"):
        BrachiateConfig(start_modes={"bar1": 1.0})
