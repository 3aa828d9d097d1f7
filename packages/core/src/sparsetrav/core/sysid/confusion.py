"""Confusion matrix of the finder over the library: hidden effect (rows) vs first name (columns).

``python -m sparsetrav.core.sysid.confusion --runs 3 [--channel joint|lidar]`` prints
it as Markdown (docs/sysid.md holds results). Each run synthesizes a log with one
drawn effect (or none), analyses it blind (``analyze_log``, every channel the log
feeds) and records the first accepted name (``none`` when nothing is accepted).

``--channel joint`` (default): the joint-state effects (actuator, battery,
dynamics) on stand logs. ``--channel lidar``: the lidar effects on stand logs with
lidar frames, synthesized through the lidar effects' ``extra["synthesize"]`` and
drawn through ``extra["draw"]`` (core never imports perception); a first name
outside the lidar effects (a joint-state channel naming something) is ``other``.
"""

from __future__ import annotations

import argparse
import pathlib
import tempfile
import time

import numpy as np

from sparsetrav.core.sysid.analyze import analyze_log
from sparsetrav.core.sysid.hidden import SEARCHABLE, draw_effect
from sparsetrav.core.sysid.library import load_library
from sparsetrav.core.sysid.synth import SynthConfig, synthesize


def _lidar_hooks():
    """(hidden effect names, draw, synthesize) of the lidar effects in the library."""
    effects = [e for e in load_library().values()
               if e.channel == "lidar" and {"draw", "synthesize"} <= set(e.extra)]
    if not effects:
        raise SystemExit("no lidar effects with draw/synthesize hooks are registered "
                         "(install sparsetrav-perception)")
    return tuple(e.name for e in effects), effects[0].extra["draw"], effects[0].extra["synthesize"]


def confusion_matrix(runs: int, seed: int = 0, duration_s: float = 10.0, channel: str = "joint"
                     ) -> tuple[list[str], list[str], np.ndarray, float]:
    """(row labels, column labels, counts[hidden, named], seconds per run)."""
    if channel == "lidar":
        hidden, draw, synth = _lidar_hooks()
        columns = [*hidden, "other", "none"]
    elif channel == "joint":
        hidden, draw, synth = SEARCHABLE, draw_effect, synthesize
        columns = [*hidden, "none"]
    else:
        raise ValueError(f"channel {channel!r}: joint or lidar")
    rows = [*hidden, "none"]
    counts = np.zeros((len(rows), len(columns)), dtype=int)
    rng = np.random.default_rng(seed)
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for row, name in enumerate(rows):
            for r in range(runs):
                truth = {} if name == "none" else {name: draw(name, rng)}
                path = pathlib.Path(tmp) / f"{name}_{r}"
                synth(path, truth, seed=int(rng.integers(1 << 30)),
                      cfg=SynthConfig(duration_s=duration_s))
                names = [e["name"] for e in analyze_log(path).summary["effects"]]
                first = names[0] if names else "none"
                counts[row, columns.index(first if first in columns else "other")] += 1
    return rows, columns, counts, (time.perf_counter() - start) / (runs * len(rows))


def to_markdown(rows: list[str], columns: list[str], counts: np.ndarray) -> str:
    head = "| hidden \\ named | " + " | ".join(columns) + " |"
    rule = "|---" * (len(columns) + 1) + "|"
    body = [f"| {label} | " + " | ".join(str(c) for c in row) + " |"
            for label, row in zip(rows, counts, strict=True)]
    return "\n".join([head, rule, *body])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3, help="logs per hidden effect")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--channel", choices=("joint", "lidar"), default="joint",
                        help="joint-state effects, or lidar effects on logs with lidar frames")
    args = parser.parse_args()
    rows, columns, counts, per_run = confusion_matrix(args.runs, args.seed, channel=args.channel)
    print(to_markdown(rows, columns, counts))
    print(f"\n{args.runs} runs per row, {per_run:.1f} s per run (synthesis + analysis)")


if __name__ == "__main__":
    main()
