"""A resumed run's bar: rate and ETA from the iterations this process runs."""

from __future__ import annotations

import io

import pytest
from tqdm import tqdm

from sparsetrav.core.learn.curve_runner import restart_bar


class Clock:
    def __init__(self) -> None:
        self.t = 1000.0

    def __call__(self) -> float:
        return self.t


def test_rate_and_eta_count_only_the_iterations_run_after_the_resume():
    clock = Clock()
    bar = tqdm(total=4500, file=io.StringIO(), smoothing=0.0, mininterval=0.0)
    bar._time = clock
    restart_bar(bar, 2562)
    assert bar.n == 2562
    for _ in range(4):  # 4 iterations at 3 s each
        clock.t += 3.0
        bar.update(1)
    d = bar.format_dict
    rate = d["rate"] if d["rate"] is not None else (d["n"] - d["initial"]) / d["elapsed"]
    assert rate == pytest.approx(1 / 3, rel=1e-6)
    assert d["n"] == 2566
    # ETA = remaining / rate: (4500 - 2566) * 3 s.
    assert (d["total"] - d["n"]) / rate == pytest.approx(1934 * 3.0, rel=1e-6)
    bar.close()


def test_restart_bar_from_zero_is_a_fresh_bar():
    clock = Clock()
    bar = tqdm(total=10, file=io.StringIO(), smoothing=0.0, mininterval=0.0)
    bar._time = clock
    bar.update(5)
    restart_bar(bar, 0)
    clock.t += 2.0
    bar.update(1)
    d = bar.format_dict
    assert d["n"] == 1 and d["initial"] == 0
    assert (d["n"] - d["initial"]) / d["elapsed"] == pytest.approx(0.5)
    bar.close()
