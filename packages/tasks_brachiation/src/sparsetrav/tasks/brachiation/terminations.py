"""The ladder tasks' terminations, declared as each config's ``terminations``
(:mod:`sparsetrav.core.env.terminations`). Their thresholds are their params: ``fell``'s
``height`` [m] and brachiate's ``stagnation`` ``seconds``; the task reads the same values
from there (``LadderTask.fall_height`` for the fall penalty, ``Brachiate.stagnation_s``
for its timer and critic state). ``fall_height=V`` / ``stagnation_s=V`` (keys of saved
runs) are aliases of those params.

| task | terminations, in logging order |
|---|---|
| jump_up | fell (base below ``height``) |
| brachiate | fell (base below ``height``, or a foot down with no hook at a bar), stagnation |
| jump_down | fell, out_of_bounds (base outside the variant's corridor) |
| traverse | fell (any phase; in brachiate the drop), stagnation, out_of_bounds (by phase) |
"""

from __future__ import annotations

import torch

from sparsetrav.core.env.term_env import TermEnv
from sparsetrav.core.env.terminations import TerminationTermConfig

# Phase ids of the traverse (its ``phases`` order).
BRACHIATE, JUMP_DOWN = 1, 2
FALL_HEIGHT = 0.45  # [m] base below this counts as fallen
STAGNATION_S = 3.0  # [s] brachiate: no progress step for this long away from the goal


def fell(env: TermEnv, height: float) -> torch.Tensor:
    """Base below ``height`` [m]."""
    return env.base_pos[:, 2] < height


def dropped(env: TermEnv, height: float) -> torch.Tensor:
    """Brachiate's fall: :func:`fell`, or a foot down with no hook at a bar."""
    return fell(env, height) | env.task.foot_down_off_bar()


def stagnated(env: TermEnv, seconds: float) -> torch.Tensor:
    """No progress step for ``seconds`` short of the goal (brachiate's timer)."""
    return env.task.stagnant(env, seconds)


def left_bounds(env: TermEnv) -> torch.Tensor:
    """Base outside the variant's clutter-free corridor (jump-down)."""
    return env.task.left_bounds.clone()


def traverse_fell(env: TermEnv, height: float) -> torch.Tensor:
    """:func:`fell` in any phase; in brachiate also the block's drop (its own height)."""
    task = env.task
    in_brachiate = task.current == BRACHIATE
    return fell(env, height) | (in_brachiate & task.blocks["brachiate"].dropped(env))


def traverse_stagnated(env: TermEnv) -> torch.Tensor:
    return (env.task.current == BRACHIATE) & env.task.blocks["brachiate"].stagnated


def traverse_left_bounds(env: TermEnv) -> torch.Tensor:
    return (env.task.current == JUMP_DOWN) & env.task.blocks["jump_down"].left_bounds


def _height() -> dict[str, float]:
    return {"height": FALL_HEIGHT}


def jump_up_terminations() -> dict[str, TerminationTermConfig]:
    return {"fell": TerminationTermConfig(fell, _height())}


def brachiate_terminations() -> dict[str, TerminationTermConfig]:
    return {"fell": TerminationTermConfig(dropped, _height()),
            "stagnation": TerminationTermConfig(stagnated, {"seconds": STAGNATION_S})}


def jump_down_terminations() -> dict[str, TerminationTermConfig]:
    return {"fell": TerminationTermConfig(fell, _height()),
            "out_of_bounds": TerminationTermConfig(left_bounds)}


def traverse_terminations() -> dict[str, TerminationTermConfig]:
    return {"fell": TerminationTermConfig(traverse_fell, _height()),
            "stagnation": TerminationTermConfig(traverse_stagnated),
            "out_of_bounds": TerminationTermConfig(traverse_left_bounds)}
