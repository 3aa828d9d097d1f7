"""Reward terms declared as data: a task config's ordered ``name -> RewardTermConfig``.

A term config names a module-level function ``func(env, **params) -> (N,)``, its
weight, whether the weight is per second (``dt_scaled``: the manager multiplies by
the control step) or per event, whether an episode that fails hands back what the
term earned since its reset (``forfeit_on_failure``, see
:mod:`~sparsetrav.core.env.rewards`), and the keyword ``params`` the function is
called with. A task config keeps its terms in a field ``rewards``
(``dict[str, RewardTermConfig]``, in the order they are logged);
:func:`build_terms` turns them into the :class:`RewardTerm` s the env sums.

What a term reads. ``env`` is a :class:`~sparsetrav.core.env.term_env.TermEnv`, the
typed view of the env at the step (shapes in its docstring); the task's own
bookkeeping (contact state, progress trackers, timers) is ``env.task``, the task the
term belongs to. A multi-phase task that composes its phases' terms calls each phase's
functions with ``env.term_env(block)``: the same view with that phase's block as
``task``.

Config edits. ``--set task.rewards.<name>.weight=0`` drops a term (the manager skips
terms at weight 0), ``task.rewards.<name>=W`` is short for ``.weight=W``,
``task.rewards.<name>.params.<key>=V`` changes a parameter; an unknown name fails
listing the task's terms. Tasks whose weights were flat config fields accept those
keys as aliases (:func:`weight_aliases`: ``fall=-100`` is ``rewards.fall.weight=-100``),
so saved run configs keep working. ``func`` is code: it is set in the task's config, not by
``--set``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import torch

from sparsetrav.core.env.rewards import RewardTerm, ended_in_success

TermFn = Callable[..., torch.Tensor]


@dataclass(frozen=True)
class RewardTermConfig:
    """One reward term: ``weight * func(env, **params)`` (× dt when ``dt_scaled``)."""

    func: TermFn
    weight: float
    dt_scaled: bool = True
    forfeit_on_failure: bool = False
    params: dict[str, Any] = field(default_factory=dict)
    opt_in: bool = False
    """Listed for runs to switch on: while its weight is 0 the term is not built."""

    #: ``task.rewards.<name>=W`` sets this field (the override machinery's shorthand)
    scalar_field: ClassVar[str] = "weight"

    def __post_init__(self) -> None:
        if not callable(self.func):
            raise ValueError(f"func={self.func!r}: a reward term's func is a function "
                             "fn(env, **params) set in the task's config, not by --set")
        if isinstance(self.weight, bool) or not isinstance(self.weight, (int, float)) \
                or not math.isfinite(self.weight):
            raise ValueError(f"weight={self.weight!r}: must be a finite number (0 drops the "
                             "term)")

    def __hash__(self) -> int:  # params is a dict: hash what identifies the term
        return hash((self.func, self.weight, self.dt_scaled, self.forfeit_on_failure,
                     tuple(sorted(self.params.items())), self.opt_in))


def success_reward(weight: float = 0.0) -> RewardTermConfig:
    """The terminal success bonus, a task config's ``rewards["success"]``: ``weight`` once,
    on the step the episode ends as a success (0: no term). ``success_bonus=W`` (the key
    of saved runs) is ``rewards.success.weight=W``."""
    return RewardTermConfig(ended_in_success, weight, dt_scaled=False)


def term_fn(config: RewardTermConfig) -> TermFn:
    """``env -> (N,)``: the config's function with its ``params`` bound."""
    if not config.params:
        return config.func
    fn = functools.partial(config.func, **config.params)
    functools.update_wrapper(fn, config.func)
    return fn


def build_terms(terms: Mapping[str, RewardTermConfig], prefix: str = "",
                wrap: Callable[[TermFn], TermFn] | None = None) -> list[RewardTerm]:
    """The manager's terms of ``terms`` (in order), named ``<prefix><name>``; ``wrap``
    (optional) maps each bound function to the one the manager calls (a phase mask).

    An ``opt_in`` term at weight 0 is declared but not built (not computed, paid or
    logged); every other term is built, weight 0 included (the manager skips paying it)."""
    built = []
    for name, config in terms.items():
        if config.opt_in and config.weight == 0.0:
            continue
        fn = term_fn(config)
        built.append(RewardTerm(f"{prefix}{name}", wrap(fn) if wrap else fn, float(config.weight),
                                dt_scaled=config.dt_scaled,
                                forfeit_on_failure=config.forfeit_on_failure))
    return built


def weight_aliases(terms: Mapping[str, RewardTermConfig],
                   **groups: tuple[str, ...]) -> dict[str, tuple[str, ...]]:
    """``override_aliases`` for a config whose term weights were flat fields: each term's
    name sets its weight (``fall=W`` is ``rewards.fall.weight=W``), and each ``group``
    (``progress=("progress_hand_l", ...)``) sets the weights of its terms together."""
    aliases = {name: (f"rewards.{name}.weight",) for name in terms}
    aliases.update({key: tuple(f"rewards.{name}.weight" for name in names)
                    for key, names in groups.items()})
    return aliases
