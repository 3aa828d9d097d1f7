"""`sparsetrav train TASK --config PRESET`: the preset is the new run's base config, the
command's options and --set on top; refused with --resume."""

from __future__ import annotations

import csv
import pathlib

from click.testing import CliRunner

from sparsetrav.cli.main import cli
from sparsetrav.core.config import load_yaml
from sparsetrav.core.learn.train_config import TrainConfig

PRESET = pathlib.Path(__file__).resolve().parents[2] / "configs" / "train" / "jump_down.yaml"


def test_train_from_a_preset(tmp_path):
    result = CliRunner().invoke(cli, [
        "train", "jump_down", "--config", str(PRESET), "--num-envs", "4", "--iterations", "1",
        "--runs", str(tmp_path), "--set", "num_steps_per_env=8",
        "--set", "task.terrain_variants=2"])
    assert result.exit_code == 0, result.output
    (run,) = tmp_path.iterdir()
    cfg = load_yaml(TrainConfig, run / "config.yaml")
    assert cfg.num_envs == 4 and cfg.exploration.std_max == 0.6
    assert "landing_hooks_free=true" in cfg.task_overrides
    assert "terrain_variants=2" in cfg.task_overrides
    rows = list(csv.DictReader((run / "terms.csv").open()))
    assert float(rows[0]["action_std"]) <= 0.6 + 1e-6
    again = CliRunner().invoke(cli, ["train", "jump_down", "--config", str(PRESET),
                                     "--resume", str(run)])
    assert again.exit_code != 0 and "--config starts a new run" in again.output
