"""The ducking task in the env runtime: registration, randomized starts/goals/obstacles,
curriculum levels, random-action rollouts with every termination kind, rsl-rl PPO."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from sparsetrav.core.env import BalanceAssistConfig
from sparsetrav.core.env.factory import make_env as make_registered_env
from sparsetrav.core.learn.train_config import TrainConfig
from sparsetrav.core.plugins import get_registry
from sparsetrav.tasks.ducking.ducking import DuckingConfig, DuckingTask
from sparsetrav.tasks.ducking.height_map import base_yaw
from sparsetrav.tasks.ducking.terrain import OverheadBarsConfig
from sparsetrav.tasks.ducking.terrain.levelled import LevelledOverheadBars, pool_levels


def test_registered_and_built_by_name():
    spec = get_registry().get("task", "ducking")
    assert spec.config is DuckingConfig and spec.factory is DuckingTask
    env = make_registered_env("ducking", num_envs=2, overrides=[
        "task.lidar=false", "task.terrain_variants=4", "task.curriculum_levels=2",
        "task.height_map.resolution=0.2"])
    obs = env.get_observations()
    assert obs["command"].shape == (2, 2)
    nx, ny = env.task.config.height_map.shape
    assert (nx, ny) == (9, 6)
    # goal (2) + base height (1) + map; then the env's contacts (4), base vel (6),
    # voltage (1), thermal (24).
    assert obs["privileged"].shape == (2, 3 + 2 * nx * ny + 35)


def test_curriculum_opens_clearance_downwards_and_count_upwards():
    terrain = LevelledOverheadBars(OverheadBarsConfig())
    assert terrain.config_at(0.0).clearance == (1.5, 1.5)
    assert terrain.config_at(0.0).count == (1, 1)
    assert terrain.config_at(0.5).clearance == pytest.approx((1.3, 1.5))
    assert terrain.config_at(0.5).count == (1, 2)
    assert terrain.config_at(1.0).clearance == pytest.approx((1.1, 1.5))
    assert terrain.config_at(1.0).count == (1, 3)
    assert terrain.config_at(0.0).clearance[0] > terrain.config_at(0.3).clearance[0]
    levels = pool_levels(32, 8)
    assert len(levels) == 32 and sorted(set(levels)) == pytest.approx(list(np.linspace(0, 1, 8)))
    assert all((levels == v).sum() == 4 for v in set(levels))
    assert pool_levels(8, 1).tolist() == [1.0] * 8
    assert pool_levels(5, 8).tolist() == pytest.approx([0.0, 0.25, 0.5, 0.75, 1.0])
    assert pool_levels(5, 2).tolist() == [0.0, 0.0, 0.0, 1.0, 1.0]


def test_bad_config_names_the_field():
    with pytest.raises(ValueError, match="curriculum_levels"):
        DuckingConfig(curriculum_levels=0)
    with pytest.raises(ValueError, match="split_height"):
        DuckingConfig(terrain=OverheadBarsConfig(clearance=(0.9, 1.5)))
    with pytest.raises(ValueError, match="goal_beyond"):
        DuckingConfig(goal_beyond=(2.0, 1.0))


def test_randomized_starts_goals_and_obstacles_stay_in_range_and_cover_it(make_ducking_env):
    # Every variant at level 1 (the full ranges); many resets of 64 envs.
    env = make_ducking_env(num_envs=64, terrain_variants=16, curriculum_levels=1, nthread=2)
    task, cfg = env.task, env.task.config
    infos = task.pool.infos
    clearances = np.concatenate([i.clearance for i in infos])
    counts = {len(i.names) for i in infos}
    diameters = np.concatenate([i.size[np.array(i.cross_section) == "cylinder"] for i in infos])
    assert clearances.min() >= 1.1 and clearances.max() <= 1.5
    assert clearances.min() < 1.2 and clearances.max() > 1.4
    assert counts == {1, 2, 3}
    assert diameters.min() >= 0.01 and diameters.max() <= 0.05

    ids = torch.arange(env.num_envs)
    env.curriculum.levels[:] = 1.0  # the goal distance follows the env's level: full at 1
    starts, yaws, goal_dx, goal_y, variants = [], [], [], [], []
    for _ in range(10):
        task.reset(env, ids)
        v = task.pool.variant_of_env.clone()
        base = env.base_pos.clone()
        # The start is clear of the obstacles, the soles on the floor (2 mm above it,
        # core.env.standing_start), so the base near its standing height (0.8148 m) by
        # what the joint offsets bend the legs.
        assert torch.all(base[:, 0] <= task.first_x[v] - cfg.start_margin + 1e-9)
        lowest = task.start_probe.lowest(env.backend.qpos.clone())
        assert torch.allclose(lowest, torch.full_like(lowest, 0.002), atol=1e-9)
        assert torch.all((base[:, 2] - 0.8148).abs() < 0.06)
        starts.append(base)
        yaws.append(base_yaw(env.base_quat))
        goal_dx.append(task.goal[:, 0] - task.last_x[v])
        goal_y.append(task.goal[:, 1].clone())
        variants.append(v)
        # Closest approach starts at the start distance; no contact or arrival yet.
        assert torch.allclose(task.closest, task.goal_distance(env))
        assert not task.touched.any() and not task.reached.any()
    yaws, goal_dx, goal_y = torch.cat(yaws), torch.cat(goal_dx), torch.cat(goal_y)
    starts = torch.cat(starts)
    assert yaws.abs().max() <= cfg.start_yaw + 1e-9 and yaws.min() < -0.25 and yaws.max() > 0.25
    assert goal_dx.min() >= 0.8 and goal_dx.max() <= 1.5
    assert goal_dx.min() < 0.9 and goal_dx.max() > 1.4
    assert goal_y.min() >= -0.5 and goal_y.max() <= 0.5
    assert goal_y.min() < -0.4 and goal_y.max() > 0.4
    # Initial-state randomization: y within the paper's +-0.5 m, spread over it.
    assert starts[:, 1].abs().max() <= 0.5 and starts[:, 1].std() > 0.2
    assert len(torch.unique(torch.cat(variants))) == 16  # every variant is used


def test_goal_distance_follows_the_env_level(make_ducking_env):
    env = make_ducking_env(num_envs=32, terrain_variants=8, curriculum_levels=1)
    task, floor = env.task, env.task.config.goal_floor
    ids = torch.arange(env.num_envs)
    env.curriculum.levels[:] = 1.0
    env.gen.manual_seed(5)
    task.reset(env, ids)
    full = task.goal - env.base_pos[:, :2]
    for level in (0.0, 0.5):
        env.curriculum.levels[:] = level
        env.gen.manual_seed(5)  # same starts, variants and full goals as above
        task.reset(env, ids)
        way = task.goal - env.base_pos[:, :2]
        torch.testing.assert_close(way, (floor + (1 - floor) * level) * full)
    assert 0.2 < (floor * full).norm(dim=1).max() < 1.0  # level 0: about one step away


def test_map_sees_the_assigned_bars_not_the_robot(make_ducking_env):
    env = make_ducking_env(num_envs=8, terrain_variants=8, curriculum_levels=1)
    task = env.task
    hmap = task.height_map.compute(env.backend, env.base_pos, base_yaw(env.base_quat))
    offsets = task.height_map.offsets.reshape(*task.config.height_map.shape, 2)
    near = (offsets[..., 0].abs() <= 0.2) & (offsets[..., 1].abs() <= 0.3)
    # Around the base: the robot (group 3) is invisible; the nearest bar is >= 0.5 m ahead.
    assert torch.all(hmap[:, 0][:, near].abs() < 1e-9)
    assert torch.all(hmap[:, 1][:, near] == task.height_map.none)
    # Moving each base under its variant's first bar centre: the clearance channel there
    # reads no more than the bar's clearance margin above its lowest point, and at least it.
    qpos = env.backend.qpos.clone()
    v = task.pool.variant_of_env
    for e in range(env.num_envs):
        info = task.pool.infos[int(v[e])]
        qpos[e, :2] = torch.as_tensor(info.endpoints[0].mean(axis=0)[:2])
    env.backend.set_state(None, qpos)
    hmap = task.height_map.compute(env.backend, env.base_pos, base_yaw(env.base_quat))
    ny = task.config.height_map.shape[1]
    ix = round((0.0 - offsets[0, 0, 0].item()) / 0.1)
    under = hmap[:, 1, ix, ny // 2]  # the point straight at the base
    for e in range(env.num_envs):
        info = task.pool.infos[int(v[e])]
        half_span = 0.5 * np.linalg.norm(info.endpoints[0, 1] - info.endpoints[0, 0])
        assert info.clearance[0] - 1e-6 <= under[e] <= info.clearance[0] + half_span * 0.1 + 0.05


def test_random_actions_64_envs_no_nan_every_termination_and_clean_resets(make_ducking_env):
    # Unassisted: the balance assist of level 0 would keep random actions from falling.
    env = make_ducking_env(num_envs=64, episode_length_s=2.0, nthread=2,
                           balance_assist=BalanceAssistConfig(enabled=False))
    task = env.task
    gen = torch.Generator().manual_seed(0)
    seen = {"base_too_low": False, "torso_tilt": False, "time_out": False}
    for _ in range(200):
        actions = torch.randn(env.num_envs, env.num_actions, generator=gen) * 0.5
        obs, reward, done, extras = env.step(actions)
        assert torch.isfinite(reward).all()
        for group in ("proprio", "command", "privileged"):
            assert torch.isfinite(obs[group]).all(), group
        logs = extras["log"]
        for kind in ("base_too_low", "torso_tilt", "time_out"):
            seen[kind] |= bool(logs.get(f"Episode_Termination/{kind}", 0.0) > 0)
        if done.any():
            ids = torch.nonzero(done).flatten()
            v = task.pool.variant_of_env[ids]
            # Reset envs restart at step 0, standing before their obstacles, bookkeeping clear.
            assert (env.episode_length_buf[ids] == 0).all()
            assert torch.all(env.base_pos[ids, 0] <= task.first_x[v] - task.config.start_margin
                             + 1e-9)
            assert torch.all(env.base_pos[ids, 2] > 0.8)
            assert not task.touched[ids].any() and not task.reached[ids].any()
            assert torch.allclose(task.closest[ids], task.goal_distance(env)[ids])
        assert not torch.any(extras["time_outs"] & env.terminated)
    assert all(seen.values()), seen
    levels = env.curriculum.levels
    assert torch.all((levels >= 0) & (levels <= 1))


def test_success_raises_the_curriculum_level(make_ducking_env):
    env = make_ducking_env(num_envs=2, randomize=False, episode_length_s=0.1)
    task = env.task
    zero = torch.zeros(2, env.num_actions)
    for _ in range(10):
        task.reached[0] = True  # env 0 "arrived", env 1 not; neither touched a bar
        _, _, done, _ = env.step(zero)
        if done.all():
            break
    assert done.all()
    assert env.curriculum.levels[0] > 0 and env.curriculum.levels[1] == 0
    assert not task.reached.any()  # cleared by the reset


def test_rsl_rl_ppo_runs_two_iterations(tmp_path, make_ducking_env):
    from rsl_rl.runners import OnPolicyRunner

    env = make_ducking_env(num_envs=8, episode_length_s=0.5)
    train_cfg = TrainConfig.smoke().rsl_rl()
    runner = OnPolicyRunner(env, train_cfg, log_dir=str(tmp_path), device="cpu")
    runner.learn(num_learning_iterations=2)
    assert runner.current_learning_iteration >= 1
    assert math.isfinite(float(env.rewards.episode_sums.sum()))
