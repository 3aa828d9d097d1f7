"""The ladder tasks' left/right mirror: an involution on every group (jump-up, brachiate),
the bar layout's endpoint swap, and equivariance of jump-up's dynamics."""

from __future__ import annotations

import pytest
import torch

from sparsetrav.core.env import DomainRandomizationConfig, EnvConfig, SparsetravEnv
from sparsetrav.core.sim import SimConfig
from sparsetrav.tasks.brachiation.brachiate import Brachiate, BrachiateConfig
from sparsetrav.tasks.brachiation.jump_up import JumpUp, JumpUpConfig
from sparsetrav.tasks.brachiation.terrain.clutter import ClutterConfig
from sparsetrav.tasks.brachiation.terrain.ladder import LadderConfig

# Clutter is the one part of a ladder scene that is not symmetric about y = 0.
NO_CLUTTER = LadderConfig(clutter=ClutterConfig(boxes=(0, 0), cylinders=(0, 0), meshes=(0, 0)))


def _env(task_cls, cfg_cls, num_envs: int = 2) -> SparsetravEnv:
    cfg = cfg_cls(lidar=False, terrain_variants=1, terrain_levels=1, ladder=NO_CLUTTER)
    return SparsetravEnv(task_cls(cfg), EnvConfig(
        num_envs=num_envs, sim=SimConfig(nthread=1),
        randomization=DomainRandomizationConfig(enabled=False)))


@pytest.fixture(scope="module")
def jump_up() -> SparsetravEnv:
    return _env(JumpUp, JumpUpConfig)


def _involution(env, groups: set[str]) -> None:
    obs = env.get_observations()
    assert set(obs.keys()) == groups
    gen = torch.Generator().manual_seed(1)
    noisy = obs.apply(lambda x: x + torch.randn(x.shape, generator=gen))
    mirrored = env.mirror.observations(noisy)
    twice = env.mirror.observations(mirrored)
    for key in groups:
        assert torch.equal(twice[key], noisy[key]), key
        if key != "phase":
            assert not torch.equal(mirrored[key], noisy[key]), key


def test_mirror_twice_is_identity_jump_up(jump_up):
    _involution(jump_up, {"proprio", "command", "privileged", "phase", "aux"})


def test_mirror_twice_is_identity_brachiate():
    _involution(_env(Brachiate, BrachiateConfig, num_envs=1),
                {"proprio", "command", "privileged", "phase", "aux"})


def test_bar_observation_of_a_symmetric_ladder_is_its_own_mirror(jump_up):
    """The robot stands on y = 0 facing +x: mirroring the bars (y negated, endpoints
    swapped) must give back the same layout."""
    env, task = jump_up, jump_up.task
    env.backend.set_state([0], task.stand_qpos[None], None)
    bars = task.privileged(env)[:1].float()
    assert torch.allclose(env.mirror.group("privileged", torch.cat(
        [bars, torch.zeros(1, env.get_observations()["privileged"].shape[1] - bars.shape[1])],
        dim=1))[:, :bars.shape[1]], bars, atol=1e-6)


def test_stepping_a_mirrored_state_gives_the_mirrored_observations(jump_up):
    """Standing under the ladder, 10 control steps of random actions from a perturbed state
    and its mirror: max |obs(mirror S) - mirror(obs(S))| < 0.05 (measured 0.031 in proprio,
    0.022 in privileged, 9e-4 in aux; the CAD's elbow axes are 0.31 deg from mirrored and
    contacts solve in their own order), while the unmirrored difference is many times
    larger, so a wrong sign or pair fails."""
    env, m, task = jump_up, jump_up.mirror, jump_up.task
    gen = torch.Generator().manual_seed(0)
    b = env.backend
    qpos, qvel = task.stand_qpos[None].clone(), torch.zeros(1, b.layout.nv, dtype=torch.float64)
    qpos[:, 1] += 0.05
    qpos[:, 7:] += 0.05 * torch.randn(qpos[:, 7:].shape, generator=gen, dtype=qpos.dtype)
    qvel += 0.2 * torch.randn(qvel.shape, generator=gen, dtype=qvel.dtype)
    qpos[:, 0] = b.qpos[0, 0]
    b.set_state(None, torch.cat([qpos, m.qpos(qpos)]), torch.cat([qvel, m.qvel(qvel)]))
    task.goal.goal_xy[1] = task.goal.goal_xy[0] * task.goal.goal_xy.new_tensor([1.0, -1.0])
    task.observe(env)
    task.begin(env, torch.arange(2))
    env.history.reset(torch.arange(2), env._proprio())
    worst, apart = {}, {}
    for _ in range(10):
        a = 0.3 * torch.randn(1, env.num_actions, generator=gen)
        obs, _, done, _ = env.step(torch.cat([a, m.action(a)]))
        assert not done.any()
        image = m.observations(obs[:1])
        for key in sorted(obs.keys()):  # iterating a TensorDict yields rows
            worst[key] = max(worst.get(key, 0.0), (obs[key][1:] - image[key]).abs().max().item())
            apart[key] = max(apart.get(key, 0.0), (obs[key][1:] - obs[key][:1]).abs().max().item())
    assert max(worst.values()) < 0.05, worst
    for key in ("proprio", "privileged", "aux"):
        assert apart[key] > 10 * max(worst[key], 1e-3), (key, apart[key], worst[key])
