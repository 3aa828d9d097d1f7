"""terms.csv: per iteration, every reward term, every termination and the action noise of
a teacher run, trimmed on resume; terms.png draws it."""

from __future__ import annotations

import pytest

from sparsetrav.core.learn.curve_runner import read_curve
from sparsetrav.core.learn.plots import plot_terms
from sparsetrav.core.learn.teacher import train_teacher
from sparsetrav.core.learn.train_config import TrainConfig


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    # 0.2-s episodes and 12 steps per iteration: episodes end in every iteration.
    cfg = TrainConfig(task="jump_down", num_envs=4, iterations=3, num_steps_per_env=12,
                      task_overrides=("lidar=false", "terrain_variants=2",
                                      "episode_length_s=0.2"))
    return train_teacher(cfg, tmp_path_factory.mktemp("runs"), progress=False)


def test_terms_hold_every_reward_term_and_termination(run):
    import pathlib

    from sparsetrav.core.env.factory import make_env

    rows = read_curve(pathlib.Path(run["run_dir"]) / "terms.csv")
    assert [r["iteration"] for r in rows] == [0, 1, 2]
    env = make_env("jump_down", 2, ["task.lidar=false", "task.terrain_variants=2"])
    rewards = {k.removeprefix("reward/") for k in rows[0] if k.startswith("reward/")}
    assert rewards == set(env.rewards.names)
    shares = [v for k, v in rows[0].items() if k.startswith("termination/")]
    assert {"termination/time_out", "termination/fell"} <= set(rows[0])
    assert all(0.0 <= s <= 1.0 for s in shares)
    # Time-outs and failures are exclusive and cover every ended episode.
    assert rows[0]["termination/time_out"] + rows[0]["termination/fell"] \
        + rows[0]["termination/out_of_bounds"] + rows[0]["termination/diverged"] \
        == pytest.approx(1.0)
    assert rows[0]["action_std"] == pytest.approx(1.0, abs=0.05)  # init_std, 3 updates in
    png = plot_terms(rows, pathlib.Path(run["run_dir"]) / "terms.png", "jump_down")
    assert png.stat().st_size > 10_000
