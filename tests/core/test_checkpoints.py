"""Checkpoint files: a bad one is refused with its path and what is wrong with it."""

from __future__ import annotations

import pathlib

import pytest
import torch

from sparsetrav.core.checkpoints import CheckpointError, load_checkpoint

COMMITTED = pathlib.Path(__file__).parents[2] / "checkpoints" / "jump_down" / "model_2750.pt"


def _half(tmp_path: pathlib.Path) -> pathlib.Path:
    data = COMMITTED.read_bytes()
    path = tmp_path / "model_2750.pt"
    path.write_bytes(data[: len(data) // 2])
    return path


def test_a_whole_checkpoint_loads_with_its_keys():
    data = load_checkpoint(COMMITTED, keys=("actor_state_dict", "iter"))
    assert data["iter"] == 2750


def test_a_truncated_checkpoint_names_the_file_and_says_truncated(tmp_path):
    path = _half(tmp_path)
    with pytest.raises(CheckpointError) as err:
        load_checkpoint(path)
    message = str(err.value)
    assert str(path) in message and "truncated" in message
    assert "\n" not in message and "PytorchStreamReader" not in message


@pytest.mark.parametrize("content, problem", [(b"", "empty file"),
                                              (b"not a checkpoint at all", "not a zip archive")])
def test_an_empty_or_foreign_file_says_so(tmp_path, content, problem):
    path = tmp_path / "model_1.pt"
    path.write_bytes(content)
    with pytest.raises(CheckpointError, match=problem):
        load_checkpoint(path)


def test_a_missing_file_says_so(tmp_path):
    with pytest.raises(CheckpointError, match="no such file"):
        load_checkpoint(tmp_path / "model_1.pt")


def test_a_checkpoint_without_the_needed_keys_lists_what_it_has(tmp_path):
    path = tmp_path / "model_1.pt"
    torch.save({"weights": 1}, path)
    with pytest.raises(CheckpointError, match=r"missing key\(s\) actor_state_dict .*has weights"):
        load_checkpoint(path, keys=("actor_state_dict",))
    torch.save([1, 2], path)
    with pytest.raises(CheckpointError, match="holds a list"):
        load_checkpoint(path)
