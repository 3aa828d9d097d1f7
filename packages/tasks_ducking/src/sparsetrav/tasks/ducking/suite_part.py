"""The sim-to-sim suite's ducking table, declared by the ducking task.

One cylindrical bar per env, diameter in ``diameters`` (0.01 … 0.05 m) × clearance in
``clearances`` (1.1 … 1.5 m), one curriculum level, ``trials`` envs per configuration;
success = goal reached without touching the bar (:class:`DuckingScorer` on the task's
``reached`` and ``touched``). Clearances below ``min_fit_clearance`` (the lowest the
robot fits under; default 1.1 m, the training range's low end) are marked not
applicable and not run. Written as a grid (diameter rows × clearance columns) and
``ducking_success.png`` (a heatmap).
"""

from __future__ import annotations

import dataclasses
import pathlib
from dataclasses import dataclass

import numpy as np
import torch

from sparsetrav.core.evaluate.parts import Configuration, PartScorer, SuitePart
from sparsetrav.core.evaluate.report import NOT_APPLICABLE, percent
from sparsetrav.core.figures import write_figure
from sparsetrav.tasks.ducking.scoring import DuckingScorer


@dataclass(frozen=True)
class DuckingTableSettings:
    """The ducking table's grid; lengths in m, times in s."""

    diameters: tuple[float, ...] = (0.01, 0.02, 0.03, 0.04, 0.05)
    clearances: tuple[float, ...] = (1.1, 1.2, 1.3, 1.4, 1.5)
    min_fit_clearance: float = 1.1
    """Clearances below this are marked not applicable and not run [m]."""
    episode_s: float | None = None
    """Episode length [s]; None keeps the task's."""


class _Scorer(PartScorer):
    def __init__(self, env) -> None:
        self.task = env.task
        self.scorer = DuckingScorer(env.num_envs)

    def update(self, env, active: torch.Tensor) -> None:
        self.scorer.update(self.task.reached, self.task.touched, active)

    def row(self) -> dict:
        return {"applicable": True, **self.scorer.summary()}


def ducking_table(rows: list[dict]) -> str:
    diameters = sorted({r["diameter"] for r in rows})
    clearances = sorted({r["clearance"] for r in rows})
    cell = {(r["diameter"], r["clearance"]): r for r in rows}
    lines = ["| diameter [m] \\ clearance [m] | " + " | ".join(f"{c:.2f}" for c in clearances)
             + " |", "|---|" + "|".join(":---:" for _ in clearances) + "|"]
    for d in diameters:
        vals = []
        for c in clearances:
            r = cell.get((d, c))
            vals.append("" if r is None else NOT_APPLICABLE if not r["applicable"]
                        else percent(r["success"]))
        lines.append(f"| {d:.3f} | " + " | ".join(vals) + " |")
    return "\n".join(lines)


def plot_ducking(rows: list[dict], path: pathlib.Path) -> pathlib.Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    diameters = sorted({r["diameter"] for r in rows})
    clearances = sorted({r["clearance"] for r in rows})
    grid = np.full((len(diameters), len(clearances)), np.nan)
    for r in rows:
        if r["applicable"]:
            grid[diameters.index(r["diameter"]), clearances.index(r["clearance"])] = r["success"]
    fig, ax = plt.subplots(figsize=(5, 3.5))
    im = ax.imshow(grid, vmin=0, vmax=100, cmap="viridis", origin="lower", aspect="auto")
    ax.set_xticks(range(len(clearances)), [f"{c:.2f}" for c in clearances])
    ax.set_yticks(range(len(diameters)), [f"{d:.3f}" for d in diameters])
    for i in range(len(diameters)):
        for j in range(len(clearances)):
            text = NOT_APPLICABLE if np.isnan(grid[i, j]) else f"{grid[i, j]:.0f}"
            ax.text(j, i, text, ha="center", va="center", color="w", fontsize=8)
    ax.set(xlabel="clearance [m]", ylabel="bar diameter [m]", title="Sim-to-sim ducking")
    fig.colorbar(im, ax=ax, label="success [%]")
    return write_figure(fig, path, dpi=120)


class DuckingTable(SuitePart):
    """The ducking part of ``sparsetrav evaluate --suite sim2sim`` (module docstring)."""

    name = "ducking"
    order = 1
    settings = DuckingTableSettings

    def configurations(self, settings: DuckingTableSettings, base, trials: int
                       ) -> list[Configuration]:
        extra = {} if settings.episode_s is None else {"episode_length_s": settings.episode_s}
        out = []
        for d in settings.diameters:
            for c in settings.clearances:
                head = {"diameter": d, "clearance": c, "trials": trials}
                if c < settings.min_fit_clearance:
                    reason = f"clearance below min_fit_clearance={settings.min_fit_clearance} m"
                    out.append(Configuration(head, skipped={
                        **head, "applicable": False, "success": None, "reason": reason}))
                    continue
                terrain = dataclasses.replace(base.terrain, count=(1, 1), slat_probability=0.0,
                                              cylinder_diameter=(d, d), clearance=(c, c))
                out.append(Configuration(
                    head, task_changes={"terrain": terrain, "curriculum_levels": 1, **extra},
                    label=f"ducking_d{d:.3f}_c{c:.2f}"))
        return out

    def scorer(self, env, settings: DuckingTableSettings) -> PartScorer:
        return _Scorer(env)

    def progress(self, row: dict) -> str:
        return f"ducking d={row['diameter']:.3f} c={row['clearance']:.2f}: success {row['success']}"

    def markdown(self, rows: list[dict]) -> str:
        return "\n".join(["## Ducking (success rate [%]; n/a: the robot does not fit)", "",
                          ducking_table(rows)])

    def plot(self, rows: list[dict], out: pathlib.Path) -> dict[str, pathlib.Path]:
        return {"ducking_png": plot_ducking(rows, out / "ducking_success.png")}

    def smoke_overrides(self, episode_s: float) -> tuple[str, ...]:
        return (f"{self.name}.diameters=[0.02]", f"{self.name}.clearances=[1.3]",
                f"{self.name}.episode_s={episode_s}")
