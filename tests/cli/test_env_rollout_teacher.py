"""`sparsetrav env rollout TASK --teacher RUN`: the run's latest checkpoint drives the env;
episodes and success rate are reported; a run of another task is refused by name."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from sparsetrav.cli.env_cmd import env
from sparsetrav.core.learn.teacher import train_teacher
from sparsetrav.core.learn.train_config import TrainConfig


@pytest.fixture(scope="module")
def jump_down_run(tmp_path_factory):
    cfg = TrainConfig(task="jump_down", num_envs=4, iterations=1, num_steps_per_env=4,
                      task_overrides=("lidar=false", "terrain_variants=2"))
    return train_teacher(cfg, tmp_path_factory.mktemp("runs"), progress=False)["run_dir"]


def _rollout(tmp_path, name, *args):
    out = tmp_path / name
    result = CliRunner().invoke(env, ["rollout", "jump_down", "--num-envs", "4", "--steps",
                                      "201", "--out", str(out), *args])
    return result, out


def test_teacher_drives_the_rollout_and_episodes_are_counted(jump_down_run, tmp_path):
    result, out = _rollout(tmp_path, "teacher", "--teacher", jump_down_run)
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "rollout.json").read_text())
    assert summary["actions"] == "policy"
    # 201 steps of 4-s episodes at 50 Hz: every env ended at least once (time-out or fall).
    assert summary["episodes"] >= 4
    assert 0.0 <= summary["success_rate"] <= 1.0
    assert "success" in result.output
    zero, zout = _rollout(tmp_path, "zero", "--set", "task.lidar=false",
                          "--set", "task.terrain_variants=2")
    assert zero.exit_code == 0, zero.output
    zero_terms = json.loads((zout / "rollout.json").read_text())["reward_terms_mean_per_step"]
    # Same env and seed; only the actions differ (the untrained teacher samples its mean,
    # which is not exactly zero), so the limit terms cannot all agree.
    assert zero_terms != summary["reward_terms_mean_per_step"]


def test_a_teacher_of_another_task_is_refused(jump_down_run, tmp_path):
    out = tmp_path / "wrong"
    result = CliRunner().invoke(env, ["rollout", "brachiate", "--num-envs", "2", "--steps", "2",
                                      "--out", str(out), "--teacher", jump_down_run])
    assert result.exit_code != 0
    assert "trained on task 'jump_down'" in result.output
