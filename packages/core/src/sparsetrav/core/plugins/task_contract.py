"""What core's evaluate / distill / pipeline read from a task, declared by the task's plugin.

A :class:`~sparsetrav.core.plugins.specs.TaskSpec` carries these beside its config
and factory; core iterates over what the registry declares and never names a task:

* :class:`TeacherSuccess` (``TaskSpec.success``): what counts as a success of a
  standalone task's first episode (the levels suite, the teacher scoring), as a
  scorer and a one-line description.
* :class:`StudentRecipe` (``TaskSpec.student``): how a student task is distilled,
  the teacher task of each of its phases (in the task's ``phases`` order), the
  adapters that rebuild a phase teacher's input from the student task's
  observations, and whether it trains the centerline head.

The env handed to scorers and adapters is the live
:class:`~sparsetrav.core.env.vec_env.SparsetravEnv` (``env.task`` is the task's object).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

if TYPE_CHECKING:
    import torch
    from tensordict import TensorDict

ObsAdapter = Callable[["TensorDict"], "TensorDict"]
"""Builds a phase teacher's input (all groups) from the student task's observations."""


class EpisodeScorer(Protocol):
    """Success of each env's first episode, fed once per control step.

    ``update(env, active)`` runs after the task's ``post_physics``; ``active`` (N,) bool
    marks the envs still in their first episode. ``success()`` is the (N,) bool result,
    latched on the step the event happened (a fall afterwards does not undo it).
    """

    def update(self, env: Any, active: torch.Tensor) -> None: ...

    def success(self) -> torch.Tensor: ...


@dataclass(frozen=True)
class TeacherSuccess:
    """A standalone task's first-episode success: ``scorer(env)`` and what it means."""

    description: str
    """One line for reports, e.g. "goal reached with no obstacle contact in the episode"."""
    scorer: Callable[[Any], EpisodeScorer]

    def __post_init__(self) -> None:
        if not self.description:
            raise ValueError("TeacherSuccess.description is empty: say in one line what a "
                             "success is")


@dataclass(frozen=True)
class StudentRecipe:
    """How a student task is distilled from its phases' teachers.

    ``teachers``: phase name -> the registered task whose run teaches that phase, one
    entry per phase of the student task (its ``phases``, in phase-id order; a
    single-phase task's one phase is usually "main"). ``teacher_inputs[phase]``
    rebuilds that phase's teacher input where the student task's observations mean
    something else than the teacher's (e.g. the goal command); other phases read them
    unchanged. ``aux_centerline``: the task emits the "aux" centerline target and its
    students train the centerline head by default.
    """

    teachers: Mapping[str, str]
    teacher_inputs: Mapping[str, ObsAdapter] = field(default_factory=dict)
    aux_centerline: bool = False

    def __post_init__(self) -> None:
        if not self.teachers:
            raise ValueError("StudentRecipe.teachers is empty: map each phase of the task "
                             "to its teacher task, in phase order")
        stray = [p for p in self.teacher_inputs if p not in self.teachers]
        if stray:
            raise ValueError(f"StudentRecipe.teacher_inputs: phases {stray} are not in "
                             f"teachers {list(self.teachers)}")


def tasks_declaring(registry: Any, attr: str) -> list[Any]:
    """The registered task specs whose ``attr`` is set, by name (conflicting names are
    left out; using one raises with both providers)."""
    from sparsetrav.core.plugins.registry import DuplicateRegistrationError

    specs = []
    for name in registry.names("task"):
        try:
            spec = registry.get("task", name)
        except DuplicateRegistrationError:
            continue
        if getattr(spec, attr, None) is not None:
            specs.append(spec)
    return specs
