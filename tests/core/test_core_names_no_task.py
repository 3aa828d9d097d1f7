"""Core knows no task by name: what it needs from a task comes through the task's spec."""

from __future__ import annotations

import pathlib
import re

import sparsetrav.core

TASKS = ("ducking", "brachiate", "jump_up", "jump_down", "traverse")
NAMED = re.compile(r"""["'](""" + "|".join(TASKS) + r""")["']""")


def test_core_source_names_no_task():
    src = pathlib.Path(sparsetrav.core.__file__).parent
    found = [f"{path.relative_to(src)}:{i}: {line.strip()}"
             for path in sorted(src.rglob("*.py"))
             for i, line in enumerate(path.read_text().splitlines(), start=1)
             if NAMED.search(line)]
    assert not found, ("core names a task (declare it in the task's plugin instead):\n"
                       + "\n".join(found))


def test_a_config_without_a_task_is_refused_naming_the_registered_ones():
    import pytest

    from sparsetrav.core.env.factory import make_env
    from sparsetrav.core.learn.distill import DistillConfig
    from sparsetrav.core.learn.train_config import TrainConfig

    assert TrainConfig().task == "" and DistillConfig().task == ""
    with pytest.raises(ValueError, match=r"no task given: name a registered task .*brachiate"):
        make_env(TrainConfig().task, 1)
