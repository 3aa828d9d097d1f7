"""The ladder tasks' terminations, declared as each config's ``terminations``
(:mod:`sparsetrav.core.env.terminations`). Each reads the rule its task keeps (the fall
height and the stagnation timer are task settings: the fall penalty, the critic state and
the traverse read the same values).

| task | terminations, in logging order |
|---|---|
| jump_up | fell (base below ``fall_height``) |
| brachiate | fell (base below ``fall_height``, or a foot down with no hook at a bar), stagnation |
| jump_down | fell, out_of_bounds (base outside the variant's corridor) |
| traverse | fell (any phase; in brachiate the drop), stagnation, out_of_bounds (by phase) |
"""

from __future__ import annotations

import torch

from sparsetrav.core.env.term_env import TermEnv
from sparsetrav.core.env.terminations import TerminationTermConfig

# Phase ids of the traverse (its ``phases`` order).
BRACHIATE, JUMP_DOWN = 1, 2


def fell(env: TermEnv) -> torch.Tensor:
    """Base below the task's ``fall_height``."""
    return env.task.fell(env)


def dropped(env: TermEnv) -> torch.Tensor:
    """Brachiate's fall: :func:`fell`, or a foot down with no hook at a bar."""
    return env.task.dropped(env)


def stagnated(env: TermEnv) -> torch.Tensor:
    """No new bar for ``stagnation_s`` short of the goal (brachiate's timer)."""
    return env.task.stagnated.clone()


def left_bounds(env: TermEnv) -> torch.Tensor:
    """Base outside the variant's clutter-free corridor (jump-down)."""
    return env.task.left_bounds.clone()


def traverse_fell(env: TermEnv) -> torch.Tensor:
    task = env.task
    in_brachiate = task.current == BRACHIATE
    return task.fell(env) | (in_brachiate & task.blocks["brachiate"].dropped(env))


def traverse_stagnated(env: TermEnv) -> torch.Tensor:
    return (env.task.current == BRACHIATE) & env.task.blocks["brachiate"].stagnated


def traverse_left_bounds(env: TermEnv) -> torch.Tensor:
    return (env.task.current == JUMP_DOWN) & env.task.blocks["jump_down"].left_bounds


def jump_up_terminations() -> dict[str, TerminationTermConfig]:
    return {"fell": TerminationTermConfig(fell)}


def brachiate_terminations() -> dict[str, TerminationTermConfig]:
    return {"fell": TerminationTermConfig(dropped),
            "stagnation": TerminationTermConfig(stagnated)}


def jump_down_terminations() -> dict[str, TerminationTermConfig]:
    return {"fell": TerminationTermConfig(fell),
            "out_of_bounds": TerminationTermConfig(left_bounds)}


def traverse_terminations() -> dict[str, TerminationTermConfig]:
    return {"fell": TerminationTermConfig(traverse_fell),
            "stagnation": TerminationTermConfig(traverse_stagnated),
            "out_of_bounds": TerminationTermConfig(traverse_left_bounds)}
