"""Exploration control: the action std stays inside ``exploration`` bounds after every PPO
update (global, per joint, scheduled), and a resumed run is bounded before its first
rollout; with no bounds the algorithm is rsl-rl's plain PPO."""

from __future__ import annotations

import pathlib

import pytest
import torch

from sparsetrav.core.learn.exploration import ExplorationConfig
from sparsetrav.core.learn.teacher import latest_checkpoint, train_teacher
from sparsetrav.core.learn.train_config import PPOConfig, TrainConfig

# A large entropy bonus pushes every std up in each update (what the committed teachers
# did slowly).
BASE = dict(task="jump_down", num_envs=4, iterations=2, num_steps_per_env=8,
            ppo=PPOConfig(entropy_coef=1.0, learning_rate=1e-2, num_learning_epochs=2,
                          num_mini_batches=2),
            task_overrides=("lidar=false", "terrain_variants=2"))
JOINT = "J17_ELBOW_YAW_L"


def _std(run_dir) -> torch.Tensor:
    ck = torch.load(latest_checkpoint(pathlib.Path(run_dir)), weights_only=False)
    return ck["actor_state_dict"]["distribution.std_param"]


def _joints(run_dir) -> list[str]:
    import json

    return json.loads((pathlib.Path(run_dir) / "action_space.json").read_text())["joints"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    free = train_teacher(TrainConfig(**BASE), root, progress=False)["run_dir"]
    bounded = train_teacher(TrainConfig(**BASE, exploration=ExplorationConfig(
        std_max=0.55, joint_std_max=(f"{JOINT}=0.52",))), root, progress=False)["run_dir"]
    return free, bounded


def test_updates_that_raise_the_std_stop_at_the_bound(runs):
    free, bounded = runs
    init = TrainConfig().policy.init_std
    assert (_std(free) > 0.56).all(), "the entropy bonus must push every std above the bound"
    std, joints = _std(bounded), _joints(bounded)
    j = joints.index(JOINT)
    assert std[j].item() == pytest.approx(0.52)
    others = torch.cat([std[:j], std[j + 1:]])
    assert torch.allclose(others, torch.full_like(others, 0.55))
    assert init < 0.52


def test_a_resume_with_a_lower_bound_starts_bounded(runs, tmp_path):
    import shutil

    _, bounded = runs
    run = tmp_path / "resumed"
    shutil.copytree(bounded, run)
    for state in run.glob("state_*.pt"):
        state.unlink()  # a committed checkpoint has no state file
    # Resume for one iteration with the learning rate at 0: the std can only move by the
    # bound, applied when training resumes.
    train_teacher(TrainConfig(**BASE), resume=run, progress=False, total_iterations=3,
                  resume_overrides=("exploration.std_max=0.4", "ppo.learning_rate=0.0"))
    std, joints = _std(run), _joints(run)
    want = torch.full((len(joints),), 0.4)
    want[joints.index(JOINT)] = 0.52  # its own bound (from the run's config) replaces 0.4
    assert torch.allclose(std, want)


def test_the_schedule_moves_the_bound_linearly_then_holds():
    cfg = ExplorationConfig(std_max=1.0, std_max_final=0.5, schedule_start=100,
                            schedule_iterations=50)
    assert [cfg.upper(i) for i in (0, 100, 125, 150, 1000)] == [1.0, 1.0, 0.75, 0.5, 0.5]
    lower, upper = ExplorationConfig(std_min=0.2, std_max=0.6,
                                     joint_std_max=("B=0.3",)).bounds(0, ["A", "B"])
    assert lower.tolist() == [0.2, 0.2] and upper.tolist() == [0.6, 0.3]


def test_no_bounds_keep_rsl_rl_ppo_and_bad_entries_are_refused():
    assert TrainConfig().rsl_rl()["algorithm"]["class_name"] == "PPO"
    assert "exploration" not in TrainConfig().rsl_rl()["algorithm"]
    with pytest.raises(ValueError, match="JOINT_NAME=STD"):
        ExplorationConfig(joint_std_max=("J1",))
    with pytest.raises(ValueError, match="needs std_max and std_max_final"):
        ExplorationConfig(std_max=1.0, schedule_iterations=10)
    with pytest.raises(ValueError, match="not action joints"):
        ExplorationConfig(joint_std_max=("NOPE=0.3",)).bounds(0, ["A"])
