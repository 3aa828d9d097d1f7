"""The ladder tasks' success rules, declared as each config's ``success``
(:mod:`sparsetrav.core.env.success`). Each reads the task's episode state and settings
(the hold times are task settings: the critic state reads the same values).

| task | an episode is a success once |
|---|---|
| jump_up | both hooks have held a bar for ``success_hang_s`` (best streak) |
| brachiate | the base came within ``goal_radius`` of the goal while hanging (latched) |
| jump_down | it landed upright (held ``success_hold_s`` when that is > 0) |
| traverse | it lands upright in the jump-down phase |
"""

from __future__ import annotations

import torch

from sparsetrav.core.env.term_env import TermEnv
from sparsetrav.tasks.brachiation.terminations import JUMP_DOWN


def hang_held(env: TermEnv) -> torch.Tensor:
    task = env.task
    return task.best_hang_steps.double() * env.dt >= task.config.success_hang_s


def goal_reached(env: TermEnv) -> torch.Tensor:
    return env.task.reached.clone()


def landed(env: TermEnv) -> torch.Tensor:
    task = env.task
    if task.config.success_hold_s > 0:
        return task.best_landed_steps.double() * env.dt >= task.config.success_hold_s
    return task.landed_upright(env)


def traverse_landed(env: TermEnv) -> torch.Tensor:
    return (env.task.current == JUMP_DOWN) & env.task.blocks["jump_down"].landed_upright(env)
