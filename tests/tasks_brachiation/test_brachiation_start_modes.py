"""Brachiation start modes: mid-ladder starts hang by both hooks from their bar, free of
penetration at placement, with the goal ahead; modes are drawn at their configured rates;
the default config starts exactly as before (bar 0)."""

from __future__ import annotations

import dataclasses
import math

import pytest
import torch

from sparsetrav.core.config.overrides import apply_overrides
from sparsetrav.core.config.schema import ConfigError
from sparsetrav.core.env import DomainRandomizationConfig, EnvConfig, SparsetravEnv
from sparsetrav.core.env.proprio import quat_rotate
from sparsetrav.tasks.brachiation.brachiate import Brachiate, BrachiateConfig
from sparsetrav.tasks.brachiation.hang_start import place_hang
from sparsetrav.tasks.brachiation.placement_check import min_contact_distance
from sparsetrav.tasks.brachiation.start_modes import START_MODES
from sparsetrav.tasks.brachiation.terrain.ladder import BRACHIATION_LADDER
from sparsetrav.tasks.brachiation.traverse import Traverse, TraverseConfig

MID = START_MODES.index("mid_ladder")
STRADDLE = START_MODES.index("straddle")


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
    env = _env(8, start_modes={"bar0": 2.0, "mid_ladder": 1.0, "straddle": 1.0})
    task, ids = env.task, torch.arange(8)
    env.curriculum.levels[:] = 1.0
    counts = torch.zeros(len(START_MODES))
    resets = 50
    for _ in range(resets):
        task.reset(env, ids)
        counts += torch.bincount(task.start_mode, minlength=len(START_MODES))
        assert (task.start_bar[task.start_mode == 0] == 0).all()
        assert (task.start_bar[task.start_mode == MID] >= 1).all()
    n = resets * 8
    for mode, p in ((0, 0.5), (MID, 0.25), (STRADDLE, 0.25)):
        assert abs(counts[mode] - n * p) <= 4 * math.sqrt(n * p * (1 - p)), counts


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
    assert cfg.start_modes == {"bar0": 1.0, "mid_ladder": 1.0, "straddle": 0.0}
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


# -- straddle starts ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def straddle_env() -> SparsetravEnv:
    return _env(4, start_modes={"bar0": 0.0, "straddle": 1.0})


def _seats(env, task, radius: torch.Tensor) -> torch.Tensor:
    """(N, 2, 3) the hooks' seats for bars of radius ``radius`` (N, 2): the reference seat
    moved along the hook's z by the radius beyond the reference 2 cm bar."""
    local = task.ref.seat_local[None].repeat(env.num_envs, 1, 1)
    local[..., 2] += radius - 0.02
    hooks = env.ids.hand_bodies
    pos, quat = env.backend.xpos[:, hooks], env.backend.xquat[:, hooks]
    return pos + quat_rotate(quat, local)


def test_straddle_placements_seat_both_hooks_without_penetration(straddle_env):
    env, task = straddle_env, straddle_env.task
    s = task.straddles
    bars = torch.arange(s.ok.shape[1])[None, :, None]
    wanted = (bars <= (task.ladder.num_bars - 3)[:, None, None]).expand_as(s.ok)
    assert torch.equal(s.ok, wanted), s.ok  # every straddle of these ladders is in reach
    triples = torch.nonzero(s.ok)
    rows = torch.arange(env.num_envs)
    zero = torch.zeros(env.num_envs, env.backend.layout.nv, dtype=torch.float64)
    for i in range(0, len(triples), env.num_envs):
        pick = triples[i:i + env.num_envs][rows % len(triples[i:i + env.num_envs])]
        v, k, side = pick.unbind(1)
        task.ladder.assign(env, rows, v)
        env.backend.set_state(rows, s.placed[v, k, side], zero)
        assert (min_contact_distance(env, rows) >= -1e-3).all()
        # Each seat on its bar's axis (x, z), the centre of mass under their midpoint.
        lead = torch.stack([torch.where(side == 0, k + 1, k), torch.where(side == 0, k, k + 1)], 1)
        seats = _seats(env, task, task.ladder.radii[v[:, None], lead])
        axes = task.ladder.centres[v[:, None], lead]
        seats[..., 2] -= 0.001  # the 1 mm lift
        err = (seats - axes)[..., [0, 2]].abs()
        assert (err < 2e-3).all(), err
        com = env.backend.output("subtree_com")[:, env.ids.base, :2]
        assert ((com - seats.mean(dim=1)[:, :2]).abs() < 2e-3).all()


def test_straddle_starts_hang_by_both_hooks_on_two_bars(straddle_env):
    env, task = straddle_env, straddle_env.task
    env.curriculum.levels[:] = 1.0
    ids = torch.arange(env.num_envs)
    for _ in range(4):
        task.reset(env, ids)
        c, start = task.contacts, task.start_bar
        assert (task.start_mode == STRADDLE).all()
        assert c.hanging.all(), c.hand_force
        assert (c.hand_force[..., 2] < -50.0).all(), c.hand_force
        got = c.hand_bar.sort(dim=1).values
        assert torch.equal(got, torch.stack([start, start + 1], dim=1)), (got, start)
        assert (env.backend.xpos[:, env.ids.foot_bodies, 2] > 0.1).all()
        assert (task.goal.bar > start).all()


def test_straddles_beyond_reach_fall_back_to_the_bar_0_hang():
    ladder = dataclasses.replace(BRACHIATION_LADDER, bar_spacing=(1.2, 1.3), num_bars=(4, 4),
                                 curriculum=())
    with pytest.warns(UserWarning, match="beyond the arms' reach"):
        env = _env(2, ladder=ladder, start_modes={"bar0": 0.0, "straddle": 1.0})
    task = env.task
    assert not task.straddles.ok.any()
    task.reset(env, torch.arange(2))
    assert (task.start_mode == 0).all() and (task.start_bar == 0).all()
    torch.testing.assert_close(env.backend.qpos, task.hang.qpos[task.ladder.variant])


def test_a_traverse_refuses_start_modes_for_its_brachiate_block():
    cfg = TraverseConfig(lidar=False, terrain_variants=1,
                         brachiate=BrachiateConfig(start_modes={"mid_ladder": 1.0}))
    with pytest.raises(ValueError, match="leave start_modes at bar0"):
        SparsetravEnv(Traverse(cfg), EnvConfig(num_envs=1, seed=0))
