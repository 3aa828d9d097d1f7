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
    init_std = TrainConfig().policy.init_std
    assert rows[0]["action_std"] == pytest.approx(init_std, abs=0.05)  # 1 update in
    assert run["terms_png"] == str(pathlib.Path(run["run_dir"]) / "terms.png")
    png = plot_terms(rows, pathlib.Path(run["run_dir"]) / "terms_again.png", "jump_down")
    assert png.stat().st_size > 10_000


def test_resume_takes_the_learning_rate_of_the_config_under_a_fixed_schedule(tmp_path):
    import pathlib

    import torch

    from sparsetrav.core.config import load_yaml, save_yaml

    cfg = TrainConfig(task="jump_down", num_envs=4, iterations=2, num_steps_per_env=12,
                      task_overrides=("lidar=false", "terrain_variants=2",
                                      "episode_length_s=0.2"))
    cfg = type(cfg)(**{**cfg.__dict__, "ppo": type(cfg.ppo)(**{**cfg.ppo.__dict__,
                                                              "schedule": "fixed",
                                                              "learning_rate": 1e-3})})
    run = pathlib.Path(train_teacher(cfg, tmp_path, progress=False)["run_dir"])
    # The saved optimizer carries another rate (as an adaptive phase would leave it) and
    # the user lowers the configured one before resuming.
    ck = run / "model_1.pt"
    saved = torch.load(ck, weights_only=False)
    for group in saved["optimizer_state_dict"]["param_groups"]:
        group["lr"] = 1e-5
    torch.save(saved, ck)
    edited = load_yaml(TrainConfig, run / "config.yaml")
    edited = type(edited)(**{**edited.__dict__, "ppo": type(edited.ppo)(
        **{**edited.ppo.__dict__, "learning_rate": 3e-4})})
    save_yaml(edited, run / "config.yaml")
    train_teacher(edited, resume=run, progress=False, total_iterations=3)
    rows = read_curve(run / "terms.csv")
    assert [r["iteration"] for r in rows] == [0, 1, 2]
    assert rows[0]["learning_rate"] == pytest.approx(1e-3)
    assert rows[2]["learning_rate"] == pytest.approx(3e-4)


def test_an_interrupted_run_still_draws_its_curve(tmp_path, monkeypatch):
    import pathlib

    from sparsetrav.core.learn.distributed import DistributedCurveRunner

    original = DistributedCurveRunner.learn

    def learn_then_ctrl_c(self, num_learning_iterations, **kwargs):
        original(self, num_learning_iterations=2, **kwargs)
        raise KeyboardInterrupt

    monkeypatch.setattr(DistributedCurveRunner, "learn", learn_then_ctrl_c)
    cfg = TrainConfig(task="jump_down", num_envs=4, iterations=10, num_steps_per_env=8,
                      task_overrides=("lidar=false", "terrain_variants=2",
                                      "episode_length_s=0.2"))
    summary = train_teacher(cfg, tmp_path, progress=False)
    assert summary["interrupted"] and summary["iterations"] == 2
    run = pathlib.Path(summary["run_dir"])
    assert (run / "curve.png").stat().st_size > 1000 and (run / "terms.png").exists()
