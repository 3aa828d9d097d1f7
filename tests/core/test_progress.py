"""Progress output: a tqdm bar on a terminal, a throttled status line in a log."""

from __future__ import annotations

import io

from tqdm import tqdm

from sparsetrav.core.learn.curve_runner import restart_bar
from sparsetrav.core.progress import LineProgress, progress


class Clock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_terminal_gets_a_tqdm_bar_and_a_log_gets_lines():
    bar = progress(total=3, file=Terminal())
    assert type(bar) is tqdm
    bar.close()
    bar = progress(total=3, file=io.StringIO())
    assert isinstance(bar, LineProgress)
    bar.close()


def test_lines_come_every_interval_with_rate_and_eta_and_no_carriage_returns():
    clock, log = Clock(), io.StringIO()
    bar = LineProgress(total=800, desc="rollout brachiate", unit="step", file=log,
                       interval=5.0, clock=clock)
    for _ in range(800):  # 0.125 s per step: 100 s in all
        clock.t += 0.125
        bar.update(1)
        bar.set_postfix(reward="1.00")  # refreshes on every call, like the training loops
    bar.close()
    text = log.getvalue()
    assert "\r" not in text
    lines = text.splitlines()
    # One at the start, one per 5 s of the 100 s, one at the close.
    assert 20 <= len(lines) <= 22, lines
    assert lines[0].startswith("rollout brachiate: 0/800 step (0%)")
    middle = next(line for line in lines if line.startswith("rollout brachiate: 400/"))
    assert "8.00 step/s" in middle and "ETA 00:50" in middle and "reward=1.00" in middle
    assert lines[-1].startswith("rollout brachiate: 800/800 step (100%)")
    assert "elapsed 01:40" in lines[-1]
    assert len(text) < 3000  # a 1000-step rollout wrote ~200 KB of bar frames before


def test_a_slow_loop_reads_seconds_per_iteration():
    clock, log = Clock(), io.StringIO()
    bar = LineProgress(total=10, desc="train", file=log, interval=5.0, clock=clock)
    for _ in range(2):
        clock.t += 4.0
        bar.update(1)
    bar.close()
    assert "4.00 s/it" in log.getvalue().splitlines()[-1]
    assert "ETA 00:32" in log.getvalue().splitlines()[-1]


def test_a_disabled_line_bar_writes_nothing():
    log = io.StringIO()
    for _ in progress(range(5), file=log, disable=True):
        pass
    assert log.getvalue() == ""


def test_a_resumed_line_bar_rates_only_the_iterations_it_runs():
    clock, log = Clock(), io.StringIO()
    bar = LineProgress(total=4500, desc="train", file=log, interval=5.0, clock=clock)
    restart_bar(bar, 2562)
    for _ in range(4):
        clock.t += 3.0
        bar.update(1)
    bar.close()
    last = log.getvalue().splitlines()[-1]
    assert last.startswith("train: 2566/4500 it")
    assert "3.00 s/it" in last and "ETA 1:36:42" in last  # 1934 iterations x 3 s
