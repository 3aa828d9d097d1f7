"""A task's success declared as data: its config's ``success``, a :class:`SuccessConfig`.

``func(env, **params) -> (N,) bool`` says whether each env's episode counts as a
success now (``env`` a :class:`~sparsetrav.core.env.term_env.TermEnv`, the task's
episode state as ``env.task``: latched goals, hold timers). The env calls it after the
step's terminations; an episode that fails now is no success whatever this says. What a
success pays is the config's reward term ``rewards["success"]``
(:func:`~sparsetrav.core.env.reward_terms.success_reward`), whether it ends the episode
``end_on_success``; the curriculum and the scorers count it.

Config edits: ``--set task.success.params.<key>=V``; ``func`` is code, set in the task's
config.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import torch

SuccessFn = Callable[..., torch.Tensor]


def never(env) -> torch.Tensor:
    """No env succeeds (a task with no success rule)."""
    return torch.zeros(env.num_envs, dtype=torch.bool)


@dataclass(frozen=True)
class SuccessConfig:
    """The success rule: ``func(env, **params)``."""

    func: SuccessFn = never
    params: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not callable(self.func):
            raise ValueError(f"func={self.func!r}: a success func is a function "
                             "fn(env, **params) set in the task's config, not by --set")

    def __hash__(self) -> int:
        return hash((self.func, tuple(sorted(self.params.items()))))


def evaluate_success(config: SuccessConfig, env) -> torch.Tensor:
    """(N,) bool of ``config`` on ``env`` (checked)."""
    mask = config.func(env, **config.params)
    if mask.dtype != torch.bool or mask.shape != (env.num_envs,):
        raise ValueError(f"success func {getattr(config.func, '__name__', config.func)!r} "
                         f"returned {mask.dtype} {tuple(mask.shape)}; expected "
                         f"({env.num_envs},) bool")
    return mask
