"""The ducking task's success rule, declared as its config's ``success``
(:mod:`sparsetrav.core.env.success`): the base came within ``goal_radius`` of the goal
during the episode and no upper-body obstacle contact happened (both latched)."""

from __future__ import annotations

import torch

from sparsetrav.core.env.term_env import TermEnv


def reached_untouched(env: TermEnv) -> torch.Tensor:
    return env.task.reached & ~env.task.touched
