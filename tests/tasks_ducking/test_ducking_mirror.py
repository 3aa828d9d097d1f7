"""The ducking env's left/right mirror: an involution on every group, the height map's
columns, and equivariance of the dynamics (mirrored state + mirrored actions -> mirrored
observations)."""

from __future__ import annotations

import pytest
import torch

from sparsetrav.core.env import DomainRandomizationConfig, EnvConfig, SparsetravEnv
from sparsetrav.core.sim import SimConfig
from sparsetrav.tasks.ducking.ducking import DuckingConfig, DuckingTask
from sparsetrav.tasks.ducking.terrain import OverheadBarsConfig

# One 2 cm bar square across the path, centred on y = 0: the world is its own mirror.
SYMMETRIC_BAR = OverheadBarsConfig(
    count=(1, 1), slat_probability=0.0, cylinder_diameter=(0.02, 0.02), clearance=(1.36, 1.36),
    length=(2.0, 2.0), along_path=(2.0, 2.0), lateral_offset=(0.0, 0.0), yaw=(0.0, 0.0),
    slope=(0.0, 0.0), support_probability=0.0)


@pytest.fixture(scope="module")
def env() -> SparsetravEnv:
    cfg = DuckingConfig(lidar=False, terrain=SYMMETRIC_BAR, terrain_variants=1,
                        curriculum_levels=1)
    return SparsetravEnv(DuckingTask(cfg), EnvConfig(
        num_envs=2, sim=SimConfig(nthread=1),
        randomization=DomainRandomizationConfig(enabled=False)))


def test_mirror_twice_is_identity_on_every_group(env):
    obs = env.get_observations()
    gen = torch.Generator().manual_seed(1)
    noisy = obs.apply(lambda x: x + torch.randn(x.shape, generator=gen))
    mirrored = env.mirror.observations(noisy)
    twice = env.mirror.observations(mirrored)
    assert set(obs.keys()) == {"proprio", "command", "privileged", "phase"}
    for key in sorted(obs.keys()):  # iterating a TensorDict yields rows
        assert torch.equal(twice[key], noisy[key]), key
    for key in ("proprio", "command", "privileged"):
        assert not torch.equal(mirrored[key], noisy[key]), key
    a = torch.randn(3, env.num_actions, generator=gen)
    assert torch.equal(env.mirror.action(env.mirror.action(a)), a)


def test_height_map_mirror_flips_its_columns(env):
    hmap = env.task.height_map
    nx, ny = hmap.config.shape
    x = torch.arange(float(hmap.size))[None]
    out = hmap.mirror_flat(x).reshape(2, nx, ny)
    assert torch.equal(out[:, :, 0], x.reshape(2, nx, ny)[:, :, -1])
    # The sample points of column iy and ny - 1 - iy are mirror images.
    pts = hmap.offsets.reshape(nx, ny, 2)
    assert torch.allclose(pts.flip(1)[..., 1], -pts[..., 1])


def _mirrored_pair(env, gen) -> None:
    """Env 1 := the mirror of a perturbed env 0 (state, goal, progress, history)."""
    b, m, task = env.backend, env.mirror, env.task
    qpos, qvel = b.qpos[:1].clone(), b.qvel[:1].clone()
    qpos[:, 1] += 0.05
    qpos[:, 7:] += 0.05 * torch.randn(qpos[:, 7:].shape, generator=gen, dtype=qpos.dtype)
    qvel += 0.2 * torch.randn(qvel.shape, generator=gen, dtype=qvel.dtype)
    b.set_state(None, torch.cat([qpos, m.qpos(qpos)]), torch.cat([qvel, m.qvel(qvel)]))
    task.goal[1] = task.goal[0] * task.goal.new_tensor([1.0, -1.0])
    task.closest[1] = task.closest[0]
    env.history.reset(torch.arange(2), env._proprio())
    env._obs = env._observations()


def test_stepping_a_mirrored_state_gives_the_mirrored_observations(env):
    """10 control steps of random actions: |obs(mirror S) - mirror(obs(S))| stays below
    0.05 (measured max 1.4e-2, in joint velocities [rad/s]; the CAD is not exactly
    symmetric: elbow axes 0.31 deg off, and contacts solve in a different order), while
    the unmirrored difference is many times larger, so a wrong sign would fail."""
    gen = torch.Generator().manual_seed(0)
    _mirrored_pair(env, gen)
    worst, apart = {}, {}
    for _ in range(10):
        a = 0.3 * torch.randn(1, env.num_actions, generator=gen)
        obs, _, done, _ = env.step(torch.cat([a, env.mirror.action(a)]))
        assert not done.any()
        image = env.mirror.observations(obs[:1])
        for key in sorted(obs.keys()):  # iterating a TensorDict yields rows
            worst[key] = max(worst.get(key, 0.0), (obs[key][1:] - image[key]).abs().max().item())
            apart[key] = max(apart.get(key, 0.0), (obs[key][1:] - obs[key][:1]).abs().max().item())
    assert max(worst.values()) < 0.05, worst
    for key in ("proprio", "command", "privileged"):
        assert apart[key] > 10 * max(worst[key], 1e-3), (key, apart[key], worst[key])
