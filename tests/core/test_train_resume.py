"""Kill a training run mid-way (SIGKILL), resume it: the same run as never interrupted."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import textwrap

import pytest
import torch

from sparsetrav.core.config import save_yaml
from sparsetrav.core.learn.teacher import train_teacher
from sparsetrav.core.learn.train_config import PolicyConfig, PPOConfig, TrainConfig

# Episodes of 0.3 s end inside every 8-step rollout, so resets, curriculum moves
# and terrain reassignment all happen between the checkpoint and the kill.
CONFIG = dict(task="jump_down", num_envs=8, iterations=6, seed=3, num_steps_per_env=8,
              save_interval=2,
              ppo=PPOConfig(num_learning_epochs=2, num_mini_batches=2),
              policy=PolicyConfig(actor_hidden=(32, 32), critic_hidden=(32, 32)),
              task_overrides=("lidar=false", "terrain_variants=2", "episode_length_s=0.3"))
KILL_AT = 3  # iteration during whose logging the process kills itself (checkpoint at 2)

CHILD = textwrap.dedent(f"""
    import os, pathlib, signal, sys
    import torch
    torch.set_num_threads(1)
    from sparsetrav.core.config import load_yaml
    from sparsetrav.core.learn import curve_runner
    from sparsetrav.core.learn.teacher import train_teacher
    from sparsetrav.core.learn.train_config import TrainConfig
    log = curve_runner.CurveLogger.log
    def log_then_die(self, it, *args, **kwargs):
        if it == {KILL_AT}:
            os.kill(os.getpid(), signal.SIGKILL)
        return log(self, it, *args, **kwargs)
    curve_runner.CurveLogger.log = log_then_die
    cfg = load_yaml(TrainConfig, pathlib.Path(sys.argv[1]))
    train_teacher(cfg, pathlib.Path(sys.argv[2]), progress=False)
""")

COMPARED = ("iteration", "env_steps", "mean_reward", "mean_episode_length", "curriculum_level",
            "success")


def _curve(run) -> list[tuple]:
    with (run / "curve.csv").open() as fh:
        return [tuple(row[k] for k in COMPARED) for row in csv.DictReader(fh)]


@pytest.fixture
def one_thread():
    before = torch.get_num_threads()
    torch.set_num_threads(1)  # the child uses one thread too: same float reductions
    yield
    torch.set_num_threads(before)


def test_killed_run_resumes_to_the_uninterrupted_result(tmp_path, one_thread):
    whole = train_teacher(TrainConfig(**CONFIG), tmp_path / "whole", progress=False)

    killed_root = tmp_path / "killed"
    save_yaml(TrainConfig(**CONFIG), tmp_path / "config.yaml")
    child = subprocess.run([sys.executable, "-c", CHILD, str(tmp_path / "config.yaml"),
                            str(killed_root)],
                           capture_output=True, text=True, env={**os.environ}, timeout=300)
    assert child.returncode == -signal.SIGKILL, child.stderr[-2000:]
    (run,) = killed_root.iterdir()
    assert (run / "model_2.pt").exists() and (run / "state_2.pt").exists()
    assert not (run / "state_0.pt").exists()  # only the latest state is kept
    assert not (run / "model_4.pt").exists()
    assert len(_curve(run)) == KILL_AT  # iterations 0..2 logged before the kill

    resumed = train_teacher(TrainConfig(**CONFIG), resume=run, progress=False)
    assert resumed["exact_resume"] is True

    whole_run = tmp_path / "whole" / os.listdir(tmp_path / "whole")[0]
    assert _curve(run) == _curve(whole_run)
    a = torch.load(whole_run / "model_5.pt", weights_only=False)
    b = torch.load(run / "model_5.pt", weights_only=False)
    for part in ("actor_state_dict", "critic_state_dict"):
        for name, value in a[part].items():
            assert torch.equal(value, b[part][name]), f"{part}.{name} differs after resume"
    assert whole["last"]["mean_reward"] == resumed["last"]["mean_reward"]


def test_resume_without_state_file_warns_and_continues(tmp_path, one_thread):
    cfg = TrainConfig(**{**CONFIG, "iterations": 3})
    first = train_teacher(cfg, tmp_path, progress=False)
    run = tmp_path / os.listdir(tmp_path)[0]
    for state in run.glob("state_*.pt"):
        state.unlink()
    with pytest.warns(UserWarning, match="not bit-exact"):
        again = train_teacher(cfg, resume=run, progress=False, total_iterations=4)
    assert again["exact_resume"] is False and again["iterations"] == 4
    assert first["iterations"] == 3


def test_run_folders_started_in_the_same_second_do_not_collide(tmp_path):
    from sparsetrav.core.learn.teacher import new_run_dir

    folders = [new_run_dir(tmp_path, "distill_traverse") for _ in range(3)]
    assert len(set(folders)) == 3 and all(f.is_dir() for f in folders)


def test_weights_only_resume_counts_the_checkpoints_iterations(tmp_path, one_thread,
                                                               monkeypatch):
    """A checkpoint copied alone (no curve, no state) into a new run folder: the bar goes
    on from the checkpoint's iteration, not from 0 of the planned total."""
    from sparsetrav.core.learn import curve_runner

    cfg = TrainConfig(**{**CONFIG, "iterations": 3})
    train_teacher(cfg, tmp_path / "first", progress=False)
    src = next((tmp_path / "first").iterdir())
    run = tmp_path / "copied"
    run.mkdir()
    for name in ("model_2.pt", "config.yaml", "action_space.json"):
        (run / name).write_bytes((src / name).read_bytes())
    starts = []
    real = curve_runner.restart_bar
    monkeypatch.setattr(curve_runner, "restart_bar",
                        lambda bar, done: (starts.append(done), real(bar, done)))
    with pytest.warns(UserWarning, match="not bit-exact"):
        train_teacher(cfg, resume=run, progress=False, total_iterations=4)
    assert starts[0] == 3  # iterations 0, 1, 2 are in the checkpoint


def test_a_committed_run_resumes_its_episodes_from_the_compressed_state(tmp_path, one_thread):
    """What a session commits (slimmed model + xz state, `python -m
    sparsetrav.core.learn.slim`) resumes with the run's own envs: the first iteration after
    the resume collects exactly what the uninterrupted run collected (same weights, same
    env state); later ones differ only by the rounded optimizer moments."""
    import warnings

    from sparsetrav.core.learn.slim import compress_state, slim_checkpoint

    whole = tmp_path / "whole"
    train_teacher(TrainConfig(**{**CONFIG, "iterations": 4}), whole, progress=False)
    train_teacher(TrainConfig(**{**CONFIG, "iterations": 3}), tmp_path / "first",
                  progress=False)
    src = next((tmp_path / "first").iterdir())
    run = tmp_path / "committed"
    run.mkdir()
    for name in ("config.yaml", "action_space.json", "curve.csv", "terms.csv"):
        (run / name).write_bytes((src / name).read_bytes())
    slim_checkpoint(src / "model_2.pt", run / "model_2.pt")
    written = compress_state(src / "model_2.pt", run / "model_2.pt")
    assert written == run / "state_2.pt.xz"
    assert written.stat().st_size < 0.6 * (src / "state_2.pt").stat().st_size
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "not bit-exact" warning: the state is found
        resumed = train_teacher(TrainConfig(**{**CONFIG, "iterations": 3}), resume=run,
                                progress=False, total_iterations=4)
    assert resumed["exact_resume"] is True
    assert _curve(run)[3] == _curve(next(whole.iterdir()))[3]
    assert not (run / "state_2.pt.xz").exists()  # the new state replaces it
