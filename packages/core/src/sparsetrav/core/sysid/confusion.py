"""Confusion matrix of the finder over the library: hidden effect (rows) vs first name (columns).

``python -m sparsetrav.core.sysid.confusion --runs 3`` prints it as Markdown
(docs/sysid.md holds a result). Each run synthesizes a log with one drawn
effect (or none), analyses it blind and records the first accepted name
(``none`` when nothing is accepted).
"""

from __future__ import annotations

import argparse
import pathlib
import tempfile
import time

import numpy as np

from sparsetrav.core.sysid.analyze import analyze_log
from sparsetrav.core.sysid.hidden import SEARCHABLE, draw_effect
from sparsetrav.core.sysid.synth import SynthConfig, synthesize


def confusion_matrix(runs: int, seed: int = 0, duration_s: float = 10.0
                     ) -> tuple[list[str], np.ndarray, float]:
    """(labels, counts[hidden, named], seconds per run); labels end with ``none``."""
    labels = [*SEARCHABLE, "none"]
    counts = np.zeros((len(labels), len(labels)), dtype=int)
    rng = np.random.default_rng(seed)
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for row, hidden in enumerate(labels):
            for r in range(runs):
                truth = {} if hidden == "none" else {hidden: draw_effect(hidden, rng)}
                path = pathlib.Path(tmp) / f"{hidden}_{r}"
                synthesize(path, truth, seed=int(rng.integers(1 << 30)),
                           cfg=SynthConfig(duration_s=duration_s))
                names = [e["name"] for e in analyze_log(path).summary["effects"]]
                counts[row, labels.index(names[0] if names else "none")] += 1
    return labels, counts, (time.perf_counter() - start) / (runs * len(labels))


def to_markdown(labels: list[str], counts: np.ndarray) -> str:
    head = "| hidden \\ named | " + " | ".join(labels) + " |"
    rule = "|---" * (len(labels) + 1) + "|"
    rows = [f"| {label} | " + " | ".join(str(c) for c in row) + " |"
            for label, row in zip(labels, counts, strict=True)]
    return "\n".join([head, rule, *rows])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3, help="logs per hidden effect")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    labels, counts, per_run = confusion_matrix(args.runs, args.seed)
    print(to_markdown(labels, counts))
    print(f"\n{args.runs} runs per row, {per_run:.1f} s per run (synthesis + analysis)")


if __name__ == "__main__":
    main()
