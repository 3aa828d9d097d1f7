"""The env runtime with a minimal standing task: VecEnv contract, resets, DR, rsl-rl PPO."""

from __future__ import annotations

import pytest
import torch

from sparsetrav.core.env import EnvConfig, RewardTerm, SparsetravEnv, Task, TaskConfig
from sparsetrav.core.env.randomization import perturb_initial_state
from sparsetrav.core.learn.train_config import TrainConfig
from sparsetrav.core.sim.backend import SimConfig


class Stand(Task):
    """Keep standing; fails below 0.5 m base height. Only for runtime tests."""

    name = "stand_test"

    def build_scene(self, env):
        return env.robot.build_scene("standing")

    def reset(self, env, env_ids):
        env.backend.reset(env_ids, keyframe=env.robot.scene_keyframes["standing"])
        qpos, qvel = env.backend.qpos[env_ids].clone(), env.backend.qvel[env_ids].clone()
        perturb_initial_state(qpos, qvel, env.env_cfg.randomization.initial_state, env.gen,
                              joints=False)
        env.backend.set_state(env_ids, qpos, qvel)

    def command(self, env):
        return torch.zeros(env.num_envs, 3)

    def privileged(self, env):
        return env.base_pos[:, 2:3]

    def reward_terms(self):
        return [RewardTerm("alive", lambda env: torch.ones(env.num_envs, dtype=torch.float64),
                           1.0)]

    def failures(self, env):
        return {"fell": env.base_pos[:, 2] < 0.5}

    def success(self, env):
        return env.episode_length_buf >= env.max_episode_length


def _env(num_envs=8, episode_s=1.0, **cfg) -> SparsetravEnv:
    return SparsetravEnv(Stand(TaskConfig(episode_length_s=episode_s, lidar=False)),
                         EnvConfig(num_envs=num_envs, **cfg))


def test_observation_groups_and_shapes():
    env = _env()
    obs = env.get_observations()
    assert env.num_actions == 23
    assert obs["proprio"].shape == (8, 4 * 75)
    assert obs["command"].shape == (8, 3)
    # task (1) + contacts (4) + base vel (6) + voltage (1) + thermal (24)
    assert obs["privileged"].shape == (8, 36)
    assert obs["phase"].shape == (8, 1)


def test_random_actions_run_reset_and_time_out_cleanly():
    env = _env(num_envs=8, episode_s=1.0)
    gen = torch.Generator().manual_seed(0)
    seen_timeout = seen_fall = False
    for _ in range(150):
        actions = torch.randn(8, env.num_actions, generator=gen) * 2.0
        obs, reward, done, extras = env.step(actions)
        assert torch.isfinite(reward).all() and torch.isfinite(obs["proprio"]).all()
        seen_timeout |= bool(extras["time_outs"].any())
        seen_fall |= bool((done & ~extras["time_outs"]).any())
        # Finished envs restart at step 0.
        assert (env.episode_length_buf[done] == 0).all()
    assert seen_timeout and seen_fall


def test_startup_randomization_stays_in_range():
    env = _env(num_envs=16)
    friction = env.backend.model_field("geom_friction")[:, :, 0]
    assert friction.min() >= 0.3 and friction.max() <= 2.0
    assert friction.std() > 0.2  # spread over the range, not one value
    kp = env.pipeline.models["pd"].kp_scale
    assert kp.min() >= 0.8 and kp.max() <= 1.2


def test_rsl_rl_ppo_runs_two_iterations(tmp_path):
    from rsl_rl.runners import OnPolicyRunner

    env = _env(num_envs=8, episode_s=0.5)
    train_cfg = TrainConfig.smoke().rsl_rl()
    runner = OnPolicyRunner(env, train_cfg, log_dir=str(tmp_path), device="cpu")
    runner.learn(num_learning_iterations=2)
    assert runner.current_learning_iteration >= 1


def test_rollout_reports_terms_and_writes_plot(tmp_path):
    import json

    from sparsetrav.core.env.rollout import RolloutConfig, rollout

    env = _env(num_envs=4, episode_s=0.3)
    summary = rollout(env, RolloutConfig(steps=30, actions="random"), tmp_path, progress=False)
    assert set(summary["reward_terms_mean_per_step"]) == set(env.rewards.names)
    # alive: weight 1 per second, so 1 * dt per step for every env
    assert summary["reward_terms_mean_per_step"]["alive"] == pytest.approx(env.dt)
    assert summary["terminations"].get("time_out", 0) > 0
    assert (tmp_path / "rewards.png").stat().st_size > 1000
    assert json.loads((tmp_path / "rollout.json").read_text())["steps"] == 30


@pytest.mark.parametrize("speed, max_qvel", [
    (5000.0, 200.0),  # MuJoCo resets the MjData itself (bad qacc warning, status 0)
    (60.0, 40.0),     # finite, no MuJoCo warning: above sim.max_qvel
])
def test_a_blown_up_state_is_diverged_its_step_pays_nothing_and_the_others_go_on(speed,
                                                                                 max_qvel):
    """An env whose physics blew up ends its episode as ``diverged``: that step's terms
    are dropped from the reward and from the episode logs, the other env is untouched."""
    env = _env(num_envs=2, episode_s=1.0, sim=SimConfig(max_qvel=max_qvel))
    env.step(torch.zeros(2, env.num_actions))
    qvel = env.backend.qvel.clone()
    qvel[0, 6:] = speed  # [rad/s]
    env.backend.set_state(None, env.backend.qpos.clone(), qvel)
    _, reward, done, extras = env.step(torch.zeros(2, env.num_actions))
    assert done.tolist() == [True, False]
    assert reward[0] == 0.0 and reward[1] > 0.0  # alive pays 1/s to the healthy env
    assert extras["log"]["Episode_Termination/diverged"] == 1.0
    # 1/s for the first of its two steps, nothing for the diverged one: 0.5/s.
    assert abs(extras["log"]["Episode_Reward/alive"].item() - 0.5) < 1e-6
    assert env.episode_length_buf.tolist() == [0, 2]
    _, _, done, _ = env.step(torch.zeros(2, env.num_actions))  # the reset env goes on
    assert not done.any()


def test_bad_max_qvel_names_the_field():
    with pytest.raises(ValueError, match=r"sim\.max_qvel"):
        SimConfig(max_qvel=0.0)
