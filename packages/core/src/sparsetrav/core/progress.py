"""Progress bars that suit where they are written: a live bar in a terminal, lines in a log.

:func:`progress` returns a ``tqdm`` when its stream is a terminal and a
:class:`LineProgress` otherwise. ``LineProgress`` is a ``tqdm`` (same
``update``, ``set_postfix``, ``reset``, ``close``, ``format_dict``) that writes
one plain line at most every ``interval`` seconds, plus the final one when it closes:
``train brachiate: 45/100 it (45%), 2.50 s/it, elapsed 01:52, ETA 02:17,
reward=1.20``. A log of a redirected run then holds a few readable lines
instead of thousands of carriage-return frames.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterable
from typing import Any, TextIO

from tqdm import tqdm

DEFAULT_INTERVAL_S = 5.0


def is_terminal(stream: Any) -> bool:
    """Whether ``stream`` is an interactive terminal (False for files, pipes, closed streams)."""
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


def _rate(per_s: float | None, unit: str) -> str:
    if not per_s:
        return f"? {unit}/s"
    return f"{per_s:.2f} {unit}/s" if per_s >= 1 else f"{1 / per_s:.2f} s/{unit}"


class LineProgress(tqdm):
    """A ``tqdm`` that prints a status line every ``interval`` seconds instead of redrawing.

    ``clock`` (seconds, monotonic) drives both the throttle and tqdm's own
    timing, so tests can run it without sleeping.
    """

    def __init__(self, iterable: Iterable | None = None, *, interval: float = DEFAULT_INTERVAL_S,
                 clock: Callable[[], float] = time.monotonic, **kwargs: Any) -> None:
        self.interval, self._clock = interval, clock
        self._last_line_t: float | None = None
        self._last_line_n: float | None = None
        self._closing = False
        # Every update reaches display(), which alone decides whether a line is due.
        kwargs.update(mininterval=0.0, miniters=1)
        super().__init__(iterable, **kwargs)
        if not self.disable:
            self._time = clock
            self.last_print_t = self.start_t = clock()

    def line(self) -> str:
        """The status line: count, share, mean rate since the start, elapsed, ETA, postfix."""
        d = self.format_dict
        n, total, unit, elapsed = d["n"], d["total"], d["unit"], d["elapsed"]
        per_s = (n - d["initial"]) / elapsed if elapsed > 0 and n > d["initial"] else None
        head = f"{d['prefix']}: " if d["prefix"] else ""
        count = f"{n}/{total} {unit} ({100 * n / total:.0f}%)" if total else f"{n} {unit}"
        parts = [head + count, _rate(per_s, unit), f"elapsed {self.format_interval(elapsed)}"]
        if total and per_s:
            parts.append(f"ETA {self.format_interval(max(total - n, 0) / per_s)}")
        if d["postfix"]:
            parts.append(d["postfix"])
        return ", ".join(parts)

    def display(self, msg: str | None = None, pos: int | None = None) -> bool:
        if self._closing:
            return False  # close() already wrote the final line; nothing to clear
        now = self._clock()
        if self._last_line_t is not None and now - self._last_line_t < self.interval:
            return False
        self._write_line(now)
        return True

    def _write_line(self, now: float) -> None:
        self._last_line_t, self._last_line_n = now, self.n
        self.fp.write(self.line() + "\n")
        self.fp.flush()

    def close(self) -> None:
        if not self.disable and not self._closing and self.n != self._last_line_n:
            self._write_line(self._clock())  # the final count, unless just written
        self._closing = True
        self.leave = False  # tqdm's leave=True would end the bar with a blank line
        super().close()


def progress(iterable: Iterable | None = None, *, file: TextIO | None = None,
             interval: float = DEFAULT_INTERVAL_S, **kwargs: Any) -> tqdm:
    """A ``tqdm`` bar on a terminal, a :class:`LineProgress` elsewhere (``file``: stderr).

    ``kwargs`` are tqdm's (``total``, ``desc``, ``unit``, ``disable``, ``leave``, ...).
    """
    file = sys.stderr if file is None else file
    if is_terminal(file):
        return tqdm(iterable, file=file, **kwargs)
    return LineProgress(iterable, file=file, interval=interval, **kwargs)
