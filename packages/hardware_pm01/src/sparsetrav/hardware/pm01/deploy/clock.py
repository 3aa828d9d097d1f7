"""Tick clocks of the control loop: wall-clock at a fixed rate, or virtual (lock-step sim).

Both give ``start()`` (time zero = now), ``now()`` [s since start] and
``wait()`` (until the next tick).
:class:`RealClock` sleeps to absolute tick times (no drift accumulates); a
tick that starts more than a period late is counted in ``overruns`` and the
schedule is moved to now (late ticks are not made up in a burst, which would
send stale commands back to back). :class:`VirtualClock` advances one period
per tick without sleeping: with the in-process sim stepping one control period
per command, the loop then runs as fast as the CPU allows, deterministically.
"""

from __future__ import annotations

import time


class RealClock:
    def __init__(self, period_s: float) -> None:
        self.period = period_s
        self.overruns = 0
        self.start()

    def start(self) -> None:
        self._t0 = time.monotonic()
        self._next = self._t0

    def now(self) -> float:
        return time.monotonic() - self._t0

    def wait(self) -> None:
        self._next += self.period
        delay = self._next - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        elif -delay > self.period:
            self.overruns += 1
            self._next = time.monotonic()


class VirtualClock:
    def __init__(self, period_s: float) -> None:
        self.period = period_s
        self.overruns = 0
        self._ticks = 0

    def start(self) -> None:
        """Virtual time keeps counting ticks (a restarted loop continues its timeline)."""

    def now(self) -> float:
        return self._ticks * self.period

    def wait(self) -> None:
        self._ticks += 1
