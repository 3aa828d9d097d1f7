"""curve.csv and terms.csv are appended row by row, rewritten only when they must be; a
resumed run keeps the rows before its checkpoint, once each."""

from __future__ import annotations

import csv
import os
import pathlib

from sparsetrav.core.learn.csv_log import AppendedCsv
from sparsetrav.core.learn.curve_runner import read_curve
from sparsetrav.core.learn.teacher import train_teacher
from sparsetrav.core.learn.train_config import PPOConfig, TrainConfig


def _rows(path) -> list[list[str]]:
    with path.open() as fh:
        return list(csv.reader(fh))


def test_new_rows_are_appended_and_the_file_rewritten_only_when_needed(tmp_path):
    path = tmp_path / "terms.csv"
    log = AppendedCsv(path)
    rows = [{"iteration": 0, "a": 1.0}]
    log.sync(rows)  # the first write always rewrites (a resumed file may hold extra rows)
    inode, before = os.stat(path).st_ino, path.read_bytes()
    rows += [{"iteration": 1, "a": 2.0}, {"iteration": 2, "a": 3.0}]
    log.sync(rows)
    assert os.stat(path).st_ino == inode and path.read_bytes().startswith(before)
    assert _rows(path) == [["iteration", "a"], ["0", "1.0"], ["1", "2.0"], ["2", "3.0"]]
    rows.append({"iteration": 3, "a": 4.0, "b": 9.0})  # a column appears: rewrite
    log.sync(rows)
    assert os.stat(path).st_ino != inode
    assert _rows(path)[0] == ["iteration", "a", "b"] and _rows(path)[-1] == ["3", "4.0", "9.0"]
    del rows[2:]  # trimmed (a resume): rewrite
    log.sync(rows)
    assert [r["iteration"] for r in read_curve(path)] == [0, 1]


def test_a_line_cut_by_a_kill_is_dropped_when_read(tmp_path):
    path = tmp_path / "curve.csv"
    path.write_text("iteration,env_steps,mean_reward\n0,10,1.5\n1,20,2.5\n2,3")
    assert [r["iteration"] for r in read_curve(path)] == [0, 1]


def test_resume_keeps_the_rows_before_the_checkpoint_without_duplicates(tmp_path, monkeypatch):
    rewrites = []
    original = AppendedCsv._rewrite

    def counted(self, rows, fields):
        rewrites.append(self.path.name)
        original(self, rows, fields)

    monkeypatch.setattr(AppendedCsv, "_rewrite", counted)
    cfg = TrainConfig(task="jump_down", num_envs=4, iterations=4, num_steps_per_env=8,
                      save_interval=2, ppo=PPOConfig(num_learning_epochs=1, num_mini_batches=2),
                      task_overrides=("lidar=false", "terrain_variants=2",
                                      "episode_length_s=0.2"))
    run = pathlib.Path(train_teacher(cfg, tmp_path, progress=False)["run_dir"])
    first = {name: read_curve(run / name) for name in ("curve.csv", "terms.csv")}
    assert [r["iteration"] for r in first["curve.csv"]] == [0, 1, 2, 3]
    assert rewrites.count("curve.csv") == 1  # written once, then appended
    # As if killed after logging iteration 3 (mid-append) with model_2 the latest checkpoint.
    for stale in ("model_3.pt", "state_3.pt"):
        (run / stale).unlink(missing_ok=True)
    with (run / "curve.csv").open("a") as fh:
        fh.write("4,99")
    train_teacher(cfg, resume=run, progress=False, total_iterations=5)
    assert rewrites.count("curve.csv") == 2  # the resume's first write drops rows 3, "4,99"
    for name, before in first.items():
        after = read_curve(run / name)
        assert [r["iteration"] for r in after] == [0, 1, 2, 3, 4], name
        kept = [{k: r[k] for k in before[0]} for r in after[:3]]
        assert _same(kept, before[:3]), name
        assert sum(1 for line in (run / name).read_text().splitlines()
                   if line.startswith("iteration")) == 1


def _same(a: list[dict], b: list[dict]) -> bool:
    import math

    return all(x.keys() == y.keys() and all(
        (math.isnan(x[k]) and math.isnan(y[k])) or x[k] == y[k] for k in x)
        for x, y in zip(a, b, strict=True))
