"""`sparsetrav evaluate RUN --suite levels` on a committed teacher, at test scale: exact
episode counts, terminations that add up, the interval of the counts, frozen levels."""

from __future__ import annotations

import json
import pathlib

import pytest
import torch
from click.testing import CliRunner

from sparsetrav.cli.evaluate_cmd import evaluate
from sparsetrav.core.env.factory import make_env
from sparsetrav.core.evaluate.binomial import clopper_pearson
from sparsetrav.core.evaluate.levels import level_overrides

RUN = pathlib.Path(__file__).parents[2] / "checkpoints" / "jump_up"
SHORT = ["--set", "task.episode_length_s=0.3", "--set", "task.terrain_variants=2"]


def test_levels_suite_counts_every_episode_once(tmp_path):
    out = tmp_path / "levels"
    result = CliRunner().invoke(evaluate, [str(RUN), "--suite", "levels", "--levels", "0,0.5",
                                           "--episodes", "4", "--out", str(out), *SHORT])
    assert result.exit_code == 0, result.output
    data = json.loads((out / "levels.json").read_text())
    assert data["task"] == "jump_up" and data["checkpoint"].endswith(".pt")
    assert [(r["level"], r["profile"]) for r in data["levels"]] == [
        (0.0, "training"), (0.5, "training"), (1.0, "validation")]
    for row in data["levels"]:
        assert row["episodes"] == 4
        assert sum(row["terminations"].values()) == 4
        assert row["rate"] == row["successes"] / 4
        assert row["ci95"] == pytest.approx(list(clopper_pearson(row["successes"], 4)))
        assert row["steps"] <= 16  # 0.3 s at 50 Hz, + 1: every episode ended by the cap
    assert "task.lidar=false" in data["overrides"]  # the run's own env: a blind teacher
    assert (out / "levels.png").stat().st_size > 0
    assert "| 1 (validation) | 4 |" in (out / "levels.md").read_text()


def test_level_overrides_freeze_the_level_and_set_the_assist():
    env = make_env("jump_up", 2, ["task.lidar=false", "task.terrain_variants=2",
                                  "env.sim.nthread=1", *level_overrides(0.25)])
    ids = torch.arange(2)
    env.curriculum.update(ids, torch.tensor([True, False]), torch.tensor([False, True]))
    assert env.curriculum.levels.tolist() == [0.25, 0.25]
    assert env.assist.scale(env.curriculum.levels).tolist() == pytest.approx([0.5, 0.5])


def test_a_folder_that_is_no_run_is_refused(tmp_path):
    result = CliRunner().invoke(evaluate, [str(tmp_path), "--suite", "levels"])
    assert result.exit_code != 0
    assert "no config.yaml" in result.output
