"""Operator commands: start, stop, a goal in the odometry frame, the jump-down trigger.

Text form (one per line on stdin, or ``--at SECONDS=COMMAND`` on the command line)::

    start              run the policy (fresh GRU state and history); refused while a check fails
    stop               damping now
    goal X Y           goal position in the odometry frame [m]
    trigger            jump-down trigger on (stays on until the next start)

Commands go through one thread-safe :class:`OperatorQueue`; the control loop
drains it at the start of every tick, so a stop acts in the tick it arrives.
"""

from __future__ import annotations

import sys
import threading
from collections import deque
from dataclasses import dataclass

KINDS = ("start", "stop", "goal", "trigger")


@dataclass(frozen=True)
class OperatorCommand:
    """``kind`` in :data:`KINDS`; ``goal_xy`` [m] for ``goal``."""

    kind: str
    goal_xy: tuple[float, float] | None = None

    @classmethod
    def parse(cls, text: str) -> OperatorCommand:
        words = text.replace(",", " ").split()
        if not words or words[0] not in KINDS:
            raise ValueError(f"operator command {text!r}: say one of start, stop, "
                             "'goal X Y', trigger")
        if words[0] == "goal":
            try:
                x, y = (float(w) for w in words[1:])
            except ValueError:
                raise ValueError(f"operator command {text!r}: goal takes two numbers, "
                                 "'goal X Y' in metres (odometry frame)") from None
            return cls("goal", (x, y))
        if len(words) != 1:
            raise ValueError(f"operator command {text!r}: {words[0]} takes no arguments")
        return cls(words[0])


class OperatorQueue:
    """Commands from any thread, optionally scheduled at a deploy-clock time [s]."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._now: deque[OperatorCommand] = deque()
        self._scheduled: list[tuple[float, OperatorCommand]] = []

    def put(self, command: OperatorCommand | str, at_s: float | None = None) -> None:
        if isinstance(command, str):
            command = OperatorCommand.parse(command)
        with self._lock:
            if at_s is None:
                self._now.append(command)
            else:
                self._scheduled.append((float(at_s), command))
                self._scheduled.sort(key=lambda item: item[0])

    def drain(self, now_s: float) -> list[OperatorCommand]:
        """Every command due at ``now_s``, in arrival (then schedule) order."""
        with self._lock:
            out = list(self._now)
            self._now.clear()
            while self._scheduled and self._scheduled[0][0] <= now_s:
                out.append(self._scheduled.pop(0)[1])
        return out


def parse_schedule(items: tuple[str, ...]) -> list[tuple[float, OperatorCommand]]:
    """``("0=start", "2.5=goal 1.0 0.0")`` -> [(0.0, start), (2.5, goal)]."""
    out = []
    for item in items:
        when, sep, text = item.partition("=")
        try:
            if not sep:
                raise ValueError
            at = float(when)
        except ValueError:
            raise ValueError(f"--at {item!r}: write SECONDS=COMMAND, e.g. --at 0=start or "
                             "--at '3=goal 1.2 0'") from None
        out.append((at, OperatorCommand.parse(text)))
    return out


def read_stdin(queue: OperatorQueue, stream=None) -> threading.Thread:
    """Read operator lines from ``stream`` (stdin) on a daemon thread; bad lines are reported."""
    stream = stream or sys.stdin

    def loop() -> None:
        for line in stream:
            if not line.strip():
                continue
            try:
                queue.put(line)
            except ValueError as exc:
                print(exc, file=sys.stderr)

    thread = threading.Thread(target=loop, name="operator-stdin", daemon=True)
    thread.start()
    return thread
