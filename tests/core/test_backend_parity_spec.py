"""A task's backend parity is its own declaration, read by the GPU check through the registry."""

from __future__ import annotations

import pytest

from sparsetrav.core.bench.gpu import parity as parity_mod
from sparsetrav.core.plugins import BackendParity, TaskSpec


class _Registry:
    def __init__(self, *specs):
        self._specs = {s.name: s for s in specs}

    def names(self, kind):
        return sorted(self._specs)

    def get(self, kind, name):
        return self._specs[name]


@pytest.mark.parametrize(("window", "bound", "field"),
                         [(0, 0.1, "window"), (10, 0.0, "max_dqpos"), (10, -1.0, "max_dqpos")])
def test_backend_parity_refuses_a_window_or_bound_that_compares_nothing(window, bound, field):
    with pytest.raises(ValueError, match=f"BackendParity.{field}="):
        BackendParity(window=window, max_dqpos=bound)


def test_parity_is_read_from_the_task_spec_and_a_task_without_one_is_refused(monkeypatch):
    declared = TaskSpec("stilts", "s", backend_parity=BackendParity(3, 0.02, ("task.x=1",)))
    fake = _Registry(declared, TaskSpec("kite", "k"))
    monkeypatch.setattr("sparsetrav.core.plugins.get_registry", lambda: fake)
    assert parity_mod.compared_tasks() == ["stilts"]
    assert parity_mod.parity_of("stilts") == BackendParity(3, 0.02, ("task.x=1",))
    with pytest.raises(ValueError, match=r"--task kite: its TaskSpec declares no backend_parity.*"
                                         r"compare one of stilts"):
        parity_mod.parity_of("kite")
    # The verdict judges against the declared bound, not a table in core.
    figures = {"max_dqpos": 0.03, "first_done_mismatch": None, "reward_sum_cpu": [1.0],
               "reward_sum_warp": [1.0], "same_state_pixels": 0.0, "pixels_along_mean": 0.0}
    verdict = parity_mod.verdict("stilts", figures)
    assert verdict["bound"] == 0.02 and not verdict["checks"]["qpos"] and not verdict["pass"]


def test_core_gpu_check_names_no_task():
    import pathlib

    src = pathlib.Path(parity_mod.__file__).parent
    for path in src.glob("*.py"):
        text = path.read_text()
        for task in ("ducking", "brachiate", "jump_up", "jump_down", "traverse"):
            assert f'"{task}"' not in text, f"{path.name} names the task {task!r}"
