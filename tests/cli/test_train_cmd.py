"""`sparsetrav train` on a tiny config: run folder, curve, checkpoints, resume."""

from __future__ import annotations

import csv

import torch
from click.testing import CliRunner

from sparsetrav.cli.main import cli
from sparsetrav.core.config import load_yaml
from sparsetrav.core.learn.train_config import TrainConfig

TINY = ["--num-envs", "8", "--set", "num_steps_per_env=8", "--set",
        "task_overrides=[lidar=false, terrain_variants=2, episode_length_s=0.3]"]


def _tiny_run(tmp_path):
    """A 2-iteration jump_down run through the CLI; its folder."""
    result = CliRunner().invoke(cli, ["train", "jump_down", "--iterations", "2", "--runs",
                                      str(tmp_path), *TINY])
    assert result.exit_code == 0, result.output
    # rsl-rl's code-state notes ("Storing git diff for ...", "Could not find git
    # repository ...") stay out of the user's output.
    assert "git diff" not in result.output and "git repository" not in result.output
    (run,) = tmp_path.iterdir()
    return run


def test_train_writes_a_run_and_resumes_it(tmp_path):
    runner, run = CliRunner(), _tiny_run(tmp_path)
    cfg = load_yaml(TrainConfig, run / "config.yaml")
    assert cfg.task == "jump_down" and cfg.num_envs == 8
    assert (run / "model_1.pt").exists() and (run / "curve.png").stat().st_size > 1000
    first = torch.load(run / "model_1.pt", weights_only=False)
    assert first["iter"] == 1

    result = runner.invoke(cli, ["train", "jump_down", "--iterations", "3", "--resume", str(run)])
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader((run / "curve.csv").open()))
    assert [int(r["iteration"]) for r in rows] == [0, 1, 2]
    assert int(rows[-1]["env_steps"]) == 3 * 8 * 8
    # Episodes of 0.3 s (15 steps) end within the first run's 16 steps: a real reward.
    assert rows[1]["mean_reward"] != "nan"
    assert torch.load(run / "model_2.pt", weights_only=False)["iter"] == 2


def test_train_bad_override_names_the_key(tmp_path):
    result = CliRunner().invoke(cli, ["train", "jump_down", "--runs", str(tmp_path),
                                      "--set", "ppo.learning_rat=1e-3"])
    assert result.exit_code != 0
    assert "learning_rate" in result.output


def test_resume_takes_ppo_overrides_and_refuses_others(tmp_path):
    runner, run = CliRunner(), _tiny_run(tmp_path)
    result = runner.invoke(cli, ["train", "jump_down", "--iterations", "3", "--resume", str(run),
                                 "--set", "ppo.learning_rate=1e-4"])
    assert result.exit_code == 0, result.output
    assert load_yaml(TrainConfig, run / "config.yaml").ppo.learning_rate == 1e-4
    rows = list(csv.DictReader((run / "terms.csv").open()))
    assert float(rows[-1]["learning_rate"]) == 1e-4 and float(rows[0]["learning_rate"]) == 3e-4
    result = runner.invoke(cli, ["train", "jump_down", "--iterations", "4", "--resume", str(run),
                                 "--set", "num_envs=4"])
    assert result.exit_code != 0
    assert "num_envs" in result.output and "only ppo.*" in result.output
