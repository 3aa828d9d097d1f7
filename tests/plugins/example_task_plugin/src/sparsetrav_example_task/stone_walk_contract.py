"""What core's evaluate / distill / pipeline read from the stone walk, all declared here.

* success (``TaskSpec.success``): the goal reached in the first episode;
* student (``TaskSpec.student``): its one phase taught by a stone-walk teacher run;
* suite part (``TaskSpec.suite_part``): ``stones``, one row per goal distance.
"""

from __future__ import annotations

import pathlib
from dataclasses import dataclass

import torch

from sparsetrav.core.evaluate import Configuration, PartScorer, SuitePart
from sparsetrav.core.plugins import StudentRecipe, TeacherSuccess


class GoalReached:
    """First-episode success: ``task.reached`` latched while the episode is active."""

    def __init__(self, env) -> None:
        self.hit = torch.zeros(env.num_envs, dtype=torch.bool)

    def update(self, env, active: torch.Tensor) -> None:
        self.hit |= env.task.reached & active

    def success(self) -> torch.Tensor:
        return self.hit.clone()


class _RowScorer(PartScorer):
    def __init__(self, env) -> None:
        self.rule = GoalReached(env)

    def update(self, env, active: torch.Tensor) -> None:
        self.rule.update(env, active)

    def row(self) -> dict:
        hit = self.rule.success()
        return {"success": 100.0 * float(hit.double().mean()),
                "per_trial": [bool(h) for h in hit]}


@dataclass(frozen=True)
class StonesTableSettings:
    goal_ahead: tuple[float, ...] = (0.5, 1.0)  # goal distances, one row each [m]
    episode_s: float | None = None  # None keeps the task's


class StonesTable(SuitePart):
    """One row per goal distance: the share of trials that reached the goal."""

    name = "stones"
    order = 10
    settings = StonesTableSettings

    def configurations(self, settings, base, trials: int) -> list[Configuration]:
        extra = {} if settings.episode_s is None else {"episode_length_s": settings.episode_s}
        return [Configuration({"goal_ahead": g, "trials": trials},
                              {"goal_ahead": g, **extra}, label=f"stones_{g:.2f}")
                for g in settings.goal_ahead]

    def scorer(self, env, settings) -> PartScorer:
        return _RowScorer(env)

    def progress(self, row: dict) -> str:
        return f"stones goal {row['goal_ahead']:.2f} m: success {row['success']:.0f} %"

    def markdown(self, rows: list[dict]) -> str:
        lines = ["## Stone walk (success rate [%])", "", "| goal ahead [m] | success |",
                 "|---|:---:|"]
        lines += [f"| {r['goal_ahead']:.2f} | {r['success']:.0f} |" for r in rows]
        return "\n".join(lines)

    def plot(self, rows: list[dict], out: pathlib.Path) -> dict[str, pathlib.Path]:
        return {}

    def smoke_overrides(self, episode_s: float) -> tuple[str, ...]:
        return (f"{self.name}.goal_ahead=[1.0]", f"{self.name}.episode_s={episode_s}")


STONE_WALK_SUCCESS = TeacherSuccess("goal reached (base within goal_radius) in the episode",
                                    GoalReached)
STONE_WALK_STUDENT = StudentRecipe(teachers={"main": "stone_walk"})
