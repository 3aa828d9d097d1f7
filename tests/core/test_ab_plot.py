"""The A/B overlay reads run folders' CSVs and compares runs at equal env steps."""

import csv
import json
import math

import pytest

from sparsetrav.core.learn.ab_plot import load_run, main, summary


def _write(folder, rows, terms):
    folder.mkdir()
    for name, data in (("curve.csv", rows), ("terms.csv", terms)):
        with (folder / name).open("w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(data[0]))
            w.writeheader()
            w.writerows(data)


def _run(folder, its, success, time_out, tilt_and_low=0.0, per_it=1000):
    rows = [{"iteration": i, "env_steps": (i + 1) * per_it, "mean_reward": 10.0 * i,
             "mean_episode_length": 50, "curriculum_level": 0.1 * i, "success": success,
             "env_steps_per_s": 100} for i in its]
    terms = [{"iteration": i, "action_std": 0.5, "termination/time_out": time_out,
              "termination/torso_tilt": 1.0 - time_out, "termination/base_too_low":
              tilt_and_low} for i in its]
    _write(folder, rows, terms)


def test_rows_after_the_resume_start_at_zero_steps_and_failures_are_not_double_counted(
        tmp_path):
    _run(tmp_path / "a", range(0, 10), success=0.25, time_out=0.4, tilt_and_low=0.3)
    rows = load_run(tmp_path / "a", from_iteration=4)
    assert [r["iteration"] for r in rows] == [5, 6, 7, 8, 9]
    assert rows[0]["env_steps"] == 1000  # one iteration's steps after the common start
    # tilt 0.6 and base-too-low 0.3 overlap; failed is 1 - time-out share = 0.6.
    assert rows[0]["failed"] == pytest.approx(0.6)


def test_summary_compares_at_the_common_env_steps(tmp_path):
    _run(tmp_path / "a", range(0, 20), success=0.1, time_out=0.9)
    _run(tmp_path / "b", range(0, 8), success=0.7, time_out=0.3)
    runs = {"a": load_run(tmp_path / "a", 0), "b": load_run(tmp_path / "b", 0)}
    out = summary(runs, window=3)
    assert out["common_env_steps"] == runs["b"][-1]["env_steps"]
    # a's window ends at b's last step count: its iterations 5..7, levels 0.5..0.7.
    assert out["runs"]["a"]["level"] == pytest.approx(0.6)
    assert out["runs"]["b"]["success"] == pytest.approx(0.7)
    assert out["runs"]["a"]["iterations"] == 19


def test_cli_writes_png_and_json(tmp_path):
    _run(tmp_path / "a", range(0, 5), success=0.1, time_out=0.9)
    _run(tmp_path / "b", range(0, 5), success=0.5, time_out=0.5)
    out = tmp_path / "ab.png"
    assert main([f"A={tmp_path / 'a'}", f"B={tmp_path / 'b'}", "--out", str(out)]) == 0
    assert out.stat().st_size > 1000
    data = json.loads(out.with_suffix(".json").read_text())
    assert set(data["runs"]) == {"A", "B"}
    assert not math.isnan(data["runs"]["B"]["failed"])


def test_cli_refuses_a_folder_without_a_curve(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(SystemExit):
        main([str(tmp_path / "empty")])
