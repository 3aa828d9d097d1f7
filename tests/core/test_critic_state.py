"""Critic-only privileged observations: ``policy.critic_extra_groups=[critic_state]`` gives
the critic the episode's time left, the progress at stake and the task's timers and flags;
the actor's inputs are unchanged and nothing changes by default."""

from __future__ import annotations

import pathlib

import pytest
import torch

from sparsetrav.core.env.factory import make_env
from sparsetrav.core.learn.teacher import latest_checkpoint, train_teacher
from sparsetrav.core.learn.train_config import PolicyConfig, PPOConfig, TrainConfig

SMALL = ["task.lidar=false", "task.terrain_variants=2"]
WIDTH = {"jump_up": 2 + 3, "brachiate": 2 + 2, "jump_down": 2 + 3, "ducking": 2 + 2}


@pytest.mark.parametrize("task", sorted(WIDTH))
def test_the_group_holds_time_left_at_stake_and_the_tasks_state(task):
    env = make_env(task, 2, [*SMALL, "env.critic_state=true"])
    plain = make_env(task, 2, SMALL)
    assert "critic_state" not in plain.get_observations().keys()  # noqa: SIM118 - TensorDict
    for _ in range(3):
        obs, _, _, _ = env.step(torch.zeros(2, env.num_actions))
        plain_obs, _, _, _ = plain.step(torch.zeros(2, plain.num_actions))
    state = obs["critic_state"]
    assert state.shape == (2, WIDTH[task])
    assert state[:, 0].tolist() == pytest.approx([1 - 3 / env.max_episode_length] * 2)
    assert state[:, 1].tolist() == pytest.approx(env.rewards.at_stake().tolist())
    for group in ("proprio", "command", "privileged"):
        assert torch.equal(obs[group], plain_obs[group]), group


def test_only_the_critic_reads_it(tmp_path):
    cfg = TrainConfig(task="jump_down", num_envs=4, iterations=1, num_steps_per_env=8,
                      ppo=PPOConfig(num_learning_epochs=1, num_mini_batches=2),
                      policy=PolicyConfig(critic_extra_groups=("critic_state",)),
                      task_overrides=("lidar=false", "terrain_variants=2"))
    rl = cfg.rsl_rl()
    assert rl["obs_groups"]["actor"] == ["proprio", "command", "privileged"]
    assert rl["obs_groups"]["critic"] == ["proprio", "command", "privileged", "critic_state"]
    assert "env.critic_state=true" in cfg.env_overrides_for_make_env()
    assert "env.critic_state=true" not in TrainConfig().env_overrides_for_make_env()
    run = pathlib.Path(train_teacher(cfg, tmp_path, progress=False)["run_dir"])
    ck = torch.load(latest_checkpoint(run), weights_only=False)
    actor_in = ck["actor_state_dict"]["mlp.0.weight"].shape[1]
    critic_in = ck["critic_state_dict"]["mlp.0.weight"].shape[1]
    assert critic_in == actor_in + WIDTH["jump_down"]
