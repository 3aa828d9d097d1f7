"""The ``--suite levels`` branch of ``sparsetrav evaluate``: arguments in, files out."""

from __future__ import annotations

import pathlib

import click


def parse_levels(text: str) -> tuple[float, ...]:
    """``"0,0.25,1"`` -> (0.0, 0.25, 1.0)."""
    try:
        return tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError as exc:
        raise click.BadParameter(f"{text!r}: comma-separated numbers in [0, 1], e.g. "
                                 "0,0.25,0.5,0.75,1", param_hint="--levels") from exc


def evaluate_levels(run: str, levels: str, episodes: int, validation: bool, seed: int,
                    out: pathlib.Path | None, overrides: tuple[str, ...]) -> dict:
    """Run the levels suite on the run folder ``run``; output defaults to the run folder."""
    from sparsetrav.core.evaluate.levels import LevelsConfig, run_levels

    cfg = LevelsConfig(levels=parse_levels(levels), episodes=episodes, validation=validation,
                       seed=seed, overrides=tuple(overrides))
    return run_levels(run, cfg, out or pathlib.Path(run), progress=click.echo)
