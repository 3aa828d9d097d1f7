"""What core's evaluation and distillation read from the ducking task (its TaskSpec fields).

Success (the levels suite and the sim-to-sim ducking table alike): the goal reached
(the task's ``reached``) with no upper-body obstacle contact in the whole episode
(``touched``), scored by :class:`~sparsetrav.tasks.ducking.scoring.DuckingScorer`.
The ducking student is taught by the ducking teacher, its observations unchanged.
"""

from __future__ import annotations

import torch

from sparsetrav.core.plugins import StudentRecipe, TeacherSuccess
from sparsetrav.tasks.ducking.ducking import DuckingTask
from sparsetrav.tasks.ducking.scoring import DuckingScorer


class DuckingEpisodeScorer:
    """:class:`DuckingScorer` fed from the task's ``reached`` and ``touched``."""

    def __init__(self, env) -> None:
        self.scorer = DuckingScorer(env.num_envs)

    def update(self, env, active: torch.Tensor) -> None:
        self.scorer.update(env.task.reached, env.task.touched, active)

    def success(self) -> torch.Tensor:
        return self.scorer.success()


DUCKING_SUCCESS = TeacherSuccess(
    "goal reached with no upper-body obstacle contact in the episode", DuckingEpisodeScorer)
DUCKING_STUDENT = StudentRecipe(teachers={DuckingTask.phases[0]: "ducking"})
