"""A truncated checkpoint or policy file: every command that reads one prints one line
naming the file and what is wrong, and exits non-zero (no traceback)."""

from __future__ import annotations

import pathlib
import shutil

import pytest
from click.testing import CliRunner

from sparsetrav.cli.main import cli

CHECKPOINTS = pathlib.Path(__file__).parents[2] / "checkpoints"


def _truncate(path: pathlib.Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _truncated_run(tmp_path: pathlib.Path, task: str) -> pathlib.Path:
    """A copy of the committed ``task`` teacher whose checkpoint lost its second half."""
    run = tmp_path / task
    shutil.copytree(CHECKPOINTS / task, run)
    (checkpoint,) = run.glob("model_*.pt")
    _truncate(checkpoint)
    return run


def _assert_one_clear_line(result, path: pathlib.Path) -> None:
    assert result.exit_code != 0
    assert result.exception is None or isinstance(result.exception, SystemExit)
    lines = result.output.strip().splitlines()
    assert len(lines) == 1, result.output
    assert lines[0].startswith("Error: ") and str(path) in lines[0]
    assert "truncated" in lines[0]
    assert "PytorchStreamReader" not in result.output and "Traceback" not in result.output


def test_env_rollout_with_a_truncated_teacher(tmp_path):
    run = _truncated_run(tmp_path, "jump_down")
    result = CliRunner().invoke(cli, ["env", "rollout", "jump_down", "--teacher", str(run),
                                      "--num-envs", "2", "--steps", "1", "--set",
                                      "task.terrain_variants=1", "--out", str(tmp_path / "out")])
    _assert_one_clear_line(result, run / "model_2750.pt")


def test_train_resume_from_a_truncated_checkpoint(tmp_path):
    run = _truncated_run(tmp_path, "jump_down")
    result = CliRunner().invoke(cli, ["train", "jump_down", "--resume", str(run),
                                      "--iterations", "2751"])
    _assert_one_clear_line(result, run / "model_2750.pt")


def test_distill_with_a_truncated_teacher(tmp_path):
    run = _truncated_run(tmp_path, "ducking")
    result = CliRunner().invoke(cli, [
        "distill", "--task", "ducking", "--teacher", f"ducking={run}", "--num-envs", "4",
        "--set", "task_overrides=[terrain_variants=1]", "--out", str(tmp_path / "runs")])
    _assert_one_clear_line(result, run / "model_2075.pt")


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    from sparsetrav.perception.export import export_untrained_student

    return export_untrained_student(tmp_path_factory.mktemp("student"))


@pytest.mark.parametrize("fmt, name", [("onnx", "policy.onnx"), ("torchscript", "policy.ts")])
def test_evaluate_a_truncated_exported_policy(exported, tmp_path, fmt, name):
    folder = tmp_path / "export"
    shutil.copytree(exported, folder)
    _truncate(folder / name)
    result = CliRunner().invoke(cli, ["evaluate", str(folder), "--format", fmt,
                                      "--trials", "1", "--out", str(tmp_path / "eval")])
    _assert_one_clear_line(result, folder / name)
