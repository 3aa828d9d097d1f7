"""Terminations declared as data: a task config's ordered ``name -> TerminationTermConfig``.

A termination names a module-level function ``func(env, **params) -> (N,) bool`` (``env``
a :class:`~sparsetrav.core.env.term_env.TermEnv`, the task's state as ``env.task``) and
the keyword ``params`` it is called with. A task config keeps them in a field
``terminations`` (``dict[str, TerminationTermConfig]``, in the order they are logged as
``Episode_Termination/<name>``). Each ends the episode as a failure (no bootstrap; the
curriculum counts it, ``forfeit_on_failure`` rewards are handed back) unless it is
marked ``time_out`` (the episode is cut: rsl-rl bootstraps its value, like the env's own
``time_out`` at ``episode_length_s``). The env adds two of its own after the task's:
``diverged`` (a failure) and ``time_out``.

What a termination reads. The view is the one the step's rewards read, built before the
step's terminations: its ``terminated`` and ``ended_in_success`` are the previous step's,
so a termination does not read them.

Config edits. ``--set task.terminations.<name>=false`` (short for ``.enabled=false``)
drops a termination, ``task.terminations.<name>.params.<key>=V`` changes a threshold;
an unknown name fails listing the task's terminations. ``func`` is code: it is set in
the task's config, not by ``--set``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import torch

TerminationFn = Callable[..., torch.Tensor]


@dataclass(frozen=True)
class TerminationTermConfig:
    """One termination: the episode ends where ``func(env, **params)`` is true."""

    func: TerminationFn
    params: dict[str, Any] = field(default_factory=dict)
    time_out: bool = False  # a cut episode (bootstrapped), not a failure
    enabled: bool = True  # False drops it (no mask, no log)

    #: ``task.terminations.<name>=false`` sets this field (the override shorthand)
    scalar_field: ClassVar[str] = "enabled"

    def __post_init__(self) -> None:
        if not callable(self.func):
            raise ValueError(f"func={self.func!r}: a termination's func is a function "
                             "fn(env, **params) set in the task's config, not by --set")

    def __hash__(self) -> int:  # params is a dict: hash what identifies the termination
        return hash((self.func, self.time_out, self.enabled,
                     tuple(sorted(self.params.items()))))


def evaluate_terminations(terms: Mapping[str, TerminationTermConfig], env,
                          time_out: bool = False) -> dict[str, torch.Tensor]:
    """``name -> (N,) bool`` of the enabled terminations in ``terms`` whose ``time_out``
    flag is ``time_out`` (failures by default), in their declared order."""
    masks = {}
    for name, config in terms.items():
        if not config.enabled or config.time_out != time_out:
            continue
        mask = config.func(env, **config.params)
        if mask.dtype != torch.bool or mask.shape != (env.num_envs,):
            raise ValueError(f"termination {name!r} returned {mask.dtype} "
                             f"{tuple(mask.shape)}; expected ({env.num_envs},) bool")
        masks[name] = mask
    return masks
