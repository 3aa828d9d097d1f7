"""Success and termination of a standalone task's first episodes, by the task's own rule.

A task declares its first-episode success in its spec (``TaskSpec.success``, a
:class:`~sparsetrav.core.plugins.TeacherSuccess`: a scorer and a one-line
description); a task with a sim-to-sim table can score with that table's own
scorer, so a teacher's rate and the table mean the same thing. Successes latch on the step the event
happens; a fall afterwards does not undo them (as in the suite). The env's own
success, which drives the curriculum and counts only episodes that do not end in
a failure, is kept beside them.

Terminations: each first episode ends in exactly one kind, the first of the
task's failure terminations (in the task's order) true on its last step, else
``diverged`` (the env's own check), else ``time_out``, or ``success`` for a task
that ends its episodes on success (``end_on_success``).
"""

from __future__ import annotations

from collections.abc import Callable

import torch

from sparsetrav.core.plugins import Registry, TeacherSuccess, get_registry
from sparsetrav.core.plugins.task_contract import tasks_declaring


def task_success(name: str, registry: Registry | None = None) -> TeacherSuccess:
    """The registered task's first-episode success rule; ValueError naming the task and
    the tasks that have one if it declares none."""
    registry = registry or get_registry()
    spec = registry.get("task", name)
    if spec.success is None:
        scored = [s.name for s in tasks_declaring(registry, "success")]
        raise ValueError(f"task {name!r} has no teacher success rule (TaskSpec.success); "
                         f"the levels suite scores {scored}")
    return spec.success


def _after(obj, name: str, then: Callable) -> None:
    """Wrap ``obj.name(env)`` on the instance: ``then(env, result)`` runs after each call."""
    original = getattr(obj, name)

    def wrapped(env):
        result = original(env)
        then(env, result)
        return result

    setattr(obj, name, wrapped)


class FirstEpisodeRecorder:
    """Scores each env's first episode; hooks the env's task (see the module docstring).

    Feed :meth:`record` from the suite's ``run_first_episodes`` (after ``post_physics``);
    the task's ``failures`` and ``success`` are wrapped to see how each episode ends.
    """

    def __init__(self, env) -> None:
        n = env.num_envs
        self.scorer = task_success(env.task.name, getattr(env, "registry", None)).scorer(env)
        self.active = torch.ones(n, dtype=torch.bool)
        self.failure_names: list[str] = []
        self._failures: dict[str, torch.Tensor] = {}
        self.kind = torch.full((n,), -1, dtype=torch.long)  # index into self.kinds
        self.env_success = torch.zeros(n, dtype=torch.bool)
        # A task with end_on_success ends an episode on its success (the env's rule).
        self.ends_on_success = bool(getattr(getattr(env.task, "config", None), "end_on_success",
                                            False))
        _after(env.task, "failures", self._on_failures)
        _after(env.task, "success", self._on_success)

    def record(self, env, active: torch.Tensor) -> None:
        self.active = active
        self.scorer.update(env, active)

    def _on_failures(self, env, failures: dict) -> None:
        if not self.failure_names:
            self.failure_names = list(failures)
        self._failures = {k: v.clone() for k, v in failures.items()}

    def _on_success(self, env, success: torch.Tensor) -> None:
        failed = env.terminated
        succeeded = success & ~failed if self.ends_on_success else torch.zeros_like(failed)
        time_out = (env.episode_length_buf >= env.max_episode_length) & ~failed & ~succeeded
        ending = self.active & (failed | time_out | succeeded) & (self.kind < 0)
        kind = torch.full_like(self.kind, len(self.failure_names) + 1)  # time_out
        kind = torch.where(succeeded, len(self.failure_names) + 2, kind)  # success
        kind = torch.where(failed, len(self.failure_names), kind)  # diverged
        for i in reversed(range(len(self.failure_names))):
            kind = torch.where(self._failures[self.failure_names[i]], i, kind)
        self.kind = torch.where(ending, kind, self.kind)
        self.env_success |= ending & success & ~failed

    @property
    def kinds(self) -> list[str]:
        ended_by_success = ["success"] if self.ends_on_success else []
        return [*self.failure_names, "diverged", "time_out", *ended_by_success]

    def summary(self) -> dict:
        """Counts over the first episodes that ended: success, the env's, terminations."""
        ended = self.kind >= 0
        success = self.scorer.success() & ended
        counts = {k: int((self.kind == i).sum()) for i, k in enumerate(self.kinds)}
        return {"episodes": int(ended.sum()), "successes": int(success.sum()),
                "env_successes": int((self.env_success & ended).sum()),
                "terminations": counts,
                "unfinished": int((~ended).sum())}
