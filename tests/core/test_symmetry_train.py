"""Symmetry augmentation as a TrainConfig setting: off changes nothing in rsl-rl's algorithm
dict; on, rsl-rl's PPO (and BoundedStdPPO) trains with mirrored mini-batches; a task
without a mirror is refused, naming the group."""

from __future__ import annotations

import math

import pytest
import torch

from sparsetrav.core.config import load_yaml, save_yaml
from sparsetrav.core.env import Task, TaskConfig
from sparsetrav.core.env.factory import make_env
from sparsetrav.core.env.mirror import EnvMirror
from sparsetrav.core.learn.bounded_ppo import BoundedStdPPO
from sparsetrav.core.learn.exploration import ExplorationConfig
from sparsetrav.core.learn.symmetry import AUGMENTATION, SymmetryConfig, augment, check_env
from sparsetrav.core.learn.train_config import PPOConfig, TrainConfig

ON = SymmetryConfig(enabled=True, use_data_augmentation=True, use_mirror_loss=True,
                    mirror_loss_coeff=0.5)


def test_off_by_default_leaves_the_algorithm_dict_alone():
    assert TrainConfig().symmetry == SymmetryConfig(enabled=False)
    off = TrainConfig().rsl_rl()["algorithm"]
    assert "symmetry_cfg" not in off
    assert off == TrainConfig(symmetry=SymmetryConfig(use_mirror_loss=True)).rsl_rl()["algorithm"]


def test_on_passes_rsl_rl_symmetry_cfg(tmp_path):
    alg = TrainConfig(symmetry=ON).rsl_rl()["algorithm"]
    assert alg["symmetry_cfg"] == {"data_augmentation_func": AUGMENTATION,
                                   "use_data_augmentation": True, "use_mirror_loss": True,
                                   "mirror_loss_coeff": 0.5}
    save_yaml(TrainConfig(symmetry=ON), tmp_path / "config.yaml")
    assert load_yaml(TrainConfig, tmp_path / "config.yaml").symmetry == ON
    with pytest.raises(ValueError, match="does nothing"):
        SymmetryConfig(enabled=True, use_data_augmentation=False)


def test_a_resume_may_turn_symmetry_on(tmp_path):
    from sparsetrav.core.config import ConfigError
    from sparsetrav.core.learn.teacher import apply_resume_overrides

    cfg = apply_resume_overrides(TrainConfig(), ("symmetry.enabled=true",), tmp_path)
    assert cfg.symmetry.enabled and "symmetry_cfg" in cfg.rsl_rl()["algorithm"]
    with pytest.raises(ConfigError, match="symmetry"):
        apply_resume_overrides(TrainConfig(), ("num_envs=8",), tmp_path)


class _NoMirror(Task):
    name = "no_mirror"

    def build_scene(self, env): ...
    def reset(self, env, env_ids): ...
    def command(self, env): ...
    def privileged(self, env): ...
    def reward_terms(self): return []
    def failures(self, env): return {}


def test_a_task_without_a_mirror_is_refused_by_name():
    with pytest.raises(NotImplementedError, match="task 'no_mirror' has no mirror for "
                                                  "observation group 'command'"):
        _NoMirror(TaskConfig()).mirror_observation(None, "command", torch.zeros(1, 2))


@pytest.fixture(scope="module")
def ducking_cfg() -> TrainConfig:
    return TrainConfig.smoke(task="ducking", num_envs=4, iterations=2, symmetry=ON,
                             exploration=ExplorationConfig(std_max=0.6),
                             task_overrides=("lidar=false", "terrain_variants=2"))


def test_augment_appends_mirrors_in_rsl_rl_shapes(ducking_cfg):
    env = make_env("ducking", 4, ducking_cfg.env_overrides_for_make_env())
    check_env(env)
    obs, acts = env.get_observations(), torch.randn(4, env.num_actions)
    out_obs, out_acts = augment(env, obs, acts)
    assert out_obs.batch_size[0] == 8 and out_acts.shape == (8, env.num_actions)
    assert torch.equal(out_acts[:4], acts)
    assert torch.equal(out_acts[4:], env.mirror.action(acts))
    assert augment(env, None, acts)[0] is None and augment(env, obs, None)[1] is None
    # Actions mirror linearly only about a symmetric nominal pose.
    env.action_offset[env.ids.action_joints[0]] += 0.1
    with pytest.raises(ValueError, match=r"action offset is 0\.1 rad from its own mirror"):
        EnvMirror(env)


def test_bounded_ppo_trains_two_iterations_with_symmetry(ducking_cfg, tmp_path):
    from rsl_rl.runners import OnPolicyRunner

    env = make_env("ducking", 4, ducking_cfg.env_overrides_for_make_env())
    runner = OnPolicyRunner(env, ducking_cfg.rsl_rl(), log_dir=str(tmp_path), device="cpu")
    alg = runner.alg
    assert isinstance(alg, BoundedStdPPO)
    assert alg.symmetry.use_data_augmentation and alg.symmetry.use_mirror_loss
    losses, update = [], alg.update
    alg.update = lambda: losses.append(update()) or losses[-1]
    runner.learn(num_learning_iterations=2)
    assert len(losses) == 2
    assert all(math.isfinite(row["symmetry"]) for row in losses)
    assert alg._std_parameter().max().item() <= 0.6 + 1e-6


def test_ppo_config_is_untouched_by_symmetry():
    assert TrainConfig(symmetry=ON).rsl_rl()["algorithm"]["class_name"] == "PPO"
    assert TrainConfig(symmetry=ON, ppo=PPOConfig(clip_param=0.1)).rsl_rl()[
        "algorithm"]["clip_param"] == 0.1


@pytest.mark.parametrize("task", ["ducking", "jump_up"])
def test_presets_with_symmetry_mirror_every_group_they_emit(task):
    import pathlib

    from sparsetrav.core.learn.train_config import load_train_config

    presets = pathlib.Path(__file__).resolve().parents[2] / "configs" / "train"
    cfg = load_train_config(presets / f"{task}.yaml", task)
    assert cfg.symmetry.enabled
    assert "symmetry_cfg" in cfg.rsl_rl()["algorithm"]
    env = make_env(task, 2, [*cfg.env_overrides_for_make_env(), "task.terrain_variants=2"])
    obs = env.get_observations()
    assert "critic_state" in obs.keys()  # noqa: SIM118 - TensorDict membership
    check_env(env)
    twice = env.mirror.observations(env.mirror.observations(obs))
    for key in sorted(obs.keys()):  # iterating a TensorDict yields rows
        assert torch.equal(twice[key], obs[key]), key
