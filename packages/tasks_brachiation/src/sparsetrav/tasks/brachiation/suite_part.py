"""The sim-to-sim suite's traverse table (paper: "Evaluation of the combined perceptive
student"), declared by the traverse task.

Rung height h in ``heights`` (1.65 … 1.90 m) at spacing s = 0.35 m, one curriculum
level, ``trials`` envs per configuration; Up / Brach / Down / Full per
:mod:`~sparsetrav.tasks.brachiation.scoring` (:class:`TraverseScorer` on the task's phase
detector, ``contacts.hanging`` and the jump-down block's ``landed_upright``).
Written as the paper's table (Configuration | h [m] | s [m] | Up | Brach. | Down |
Full, success rates in %) and ``traverse_success.png`` (the four rates against h).
"""

from __future__ import annotations

import dataclasses
import pathlib
from dataclasses import dataclass

import numpy as np
import torch

from sparsetrav.core.evaluate.parts import Configuration, PartScorer, SuitePart
from sparsetrav.core.evaluate.report import percent
from sparsetrav.core.figures import write_figure
from sparsetrav.tasks.brachiation.scoring import DOWN_HOLD_S, UP_HOLD_S, TraverseScorer

PAPER_HEIGHTS = (1.65, 1.70, 1.75, 1.80, 1.85, 1.90)
HEADER = ("Configuration", "h [m]", "s [m]", "Up", "Brach.", "Down", "Full")


@dataclass(frozen=True)
class TraverseTableSettings:
    """The traverse table's grid; lengths in m, times in s."""

    heights: tuple[float, ...] = PAPER_HEIGHTS
    """First-rung heights h [m]."""
    spacing: float = 0.35
    """Bar spacing s [m]."""
    episode_s: float | None = None
    """Episode length [s]; None keeps the task's (20 s)."""
    up_hold_s: float = UP_HOLD_S
    down_hold_s: float = DOWN_HOLD_S


class _Scorer(PartScorer):
    def __init__(self, env, settings: TraverseTableSettings) -> None:
        task = env.task
        for attr in ("contacts", "blocks", "phases"):
            if not hasattr(task, attr):
                raise TypeError(f"task {task.name!r} lacks {attr!r}: the traverse part needs "
                                "the traverse task's phase detector")
        self.task = task
        self.scorer = TraverseScorer(env.num_envs, env.dt, settings.up_hold_s,
                                     settings.down_hold_s,
                                     down_phase=task.phases.index("jump_down"))

    def update(self, env, active: torch.Tensor) -> None:
        task = self.task
        self.scorer.update(task.phase(env), task.contacts.hanging,
                           task.blocks["jump_down"].landed_upright(env), active)

    def row(self) -> dict:
        out = self.scorer.outcome()
        return {**out.rates(), "per_trial": out.per_trial()}


def traverse_table(rows: list[dict], label: str) -> str:
    """The paper's table: a section row, then one row per configuration."""
    lines = ["| " + " | ".join(HEADER) + " |",
             "|" + "|".join(["---"] + [":---:"] * (len(HEADER) - 1)) + "|"]
    if rows:
        trials = sorted({r["trials"] for r in rows})
        each = f"{trials[0]} trials each" if len(trials) == 1 else "trials per row vary"
        lines.append(f"| *{label} ({each})* |" + " |" * (len(HEADER) - 1))
    for r in rows:
        lines.append(f"|  | {r['h']:.2f} | {r['s']:.2f} | {percent(r['up'])} | "
                     f"{percent(r['brach'])} | {percent(r['down'])} | {percent(r['full'])} |")
    return "\n".join(lines)


def plot_traverse(rows: list[dict], path: pathlib.Path) -> pathlib.Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h = [r["h"] for r in rows]
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for key, label, marker in (("up", "Up", "o"), ("brach", "Brach.", "s"),
                               ("down", "Down", "^"), ("full", "Full", "D")):
        y = [np.nan if r[key] is None else r[key] for r in rows]
        ax.plot(h, y, marker=marker, label=label)
    ax.set(xlabel="rung height h [m]", ylabel="success [%]", ylim=(-5, 105),
           title=f"Sim-to-sim traverse, s = {rows[0]['s']:.2f} m")
    ax.grid(alpha=0.3)
    ax.legend()
    return write_figure(fig, path, dpi=120)


class TraverseTable(SuitePart):
    """The traverse part of ``sparsetrav evaluate --suite sim2sim`` (module docstring)."""

    name = "traverse"
    order = 0
    settings = TraverseTableSettings

    def configurations(self, settings: TraverseTableSettings, base, trials: int
                       ) -> list[Configuration]:
        extra = {} if settings.episode_s is None else {"episode_length_s": settings.episode_s}
        out = []
        for h in settings.heights:
            ladder = dataclasses.replace(base.ladder, bar_height=(h, h),
                                         bar_spacing=(settings.spacing, settings.spacing))
            out.append(Configuration(
                head={"h": h, "s": settings.spacing, "trials": trials},
                task_changes={"ladder": ladder, "terrain_levels": 1, **extra},
                label=f"traverse_h{h:.2f}"))
        return out

    def scorer(self, env, settings: TraverseTableSettings) -> PartScorer:
        return _Scorer(env, settings)

    def progress(self, row: dict) -> str:
        return (f"traverse h={row['h']:.2f} s={row['s']:.2f}: up {row['up']} brach "
                f"{row['brach']} down {row['down']} full {row['full']}")

    def markdown(self, rows: list[dict]) -> str:
        return "\n".join(["## Traverse (success rate [%]; Brach. and Down conditional on the "
                          "previous phase, as in the paper)", "",
                          traverse_table(rows, "Sim-to-sim, MuJoCo")])

    def plot(self, rows: list[dict], out: pathlib.Path) -> dict[str, pathlib.Path]:
        return {"traverse_png": plot_traverse(rows, out / "traverse_success.png")}

    def smoke_overrides(self, episode_s: float) -> tuple[str, ...]:
        return (f"{self.name}.heights=[1.70]", f"{self.name}.episode_s={episode_s}")
