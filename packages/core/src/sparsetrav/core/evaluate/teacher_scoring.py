"""Success and termination of a standalone teacher's first episodes, by the suite's rules.

A teacher task (jump-up, brachiate, jump-down, ducking) is scored with the
sim-to-sim suite's own scorers (:mod:`~sparsetrav.core.evaluate.scoring`), so
a teacher's rate and the suite's tables mean the same thing:

* ``jump_up`` — **Up**: hanging (``contacts.hanging``) ``UP_HOLD_S`` in a row
  (:class:`TraverseScorer` in the traverse's jump-up phase).
* ``brachiate`` — **Brach**: the goal reached while hanging with a hook on the
  goal bar (``Brachiate.at_goal_hanging``, latched in the task's ``reached``):
  the traverse's jump-down trigger. The standalone episode starts hanging, so
  the suite's prerequisite Up is given.
* ``jump_down`` — **Down**: after the trigger, landed upright with the hooks
  free (``landed_upright``) ``DOWN_HOLD_S`` in a row. Up and Brach are given
  (the episode starts hanging at the bar the traverse would have reached).
* ``ducking`` — the suite's ducking success: goal reached (``reached``) and no
  upper-body obstacle contact in the whole episode (``touched``)
  (:class:`DuckingScorer`).

These latch on the step the event happens; a fall afterwards does not undo
them (as in the suite). The env's own success, which drives the curriculum
and counts only episodes that do not end in a failure, is kept beside them.

Terminations: each first episode ends in exactly one kind, the first of the
task's failure terminations (in the task's order) true on its last step, else
``diverged`` (the env's own check), else ``time_out``, or ``success`` for a task
that ends its episodes on success (``end_on_success``).
"""

from __future__ import annotations

from collections.abc import Callable

import torch

from sparsetrav.core.evaluate.scoring import DuckingScorer, TraverseScorer

JUMP_UP, BRACHIATE, JUMP_DOWN = 0, 1, 2  # the traverse's phase indices

SUCCESS_DEFINITIONS = {
    "jump_up": "Up: hanging (both hooks at a bar and loaded, feet free) 0.5 s in a row",
    "brachiate": "Brach: goal bar reached while hanging, a hook on the goal bar",
    "jump_down": "Down: after the trigger, landed upright with the hooks free 0.5 s in a row",
    "ducking": "goal reached with no upper-body obstacle contact in the episode",
}


class _LadderPhase:
    """One traverse phase of :class:`TraverseScorer`, the earlier phases' events given."""

    def __init__(self, env, event: str) -> None:
        self.event = event
        self.scorer = TraverseScorer(env.num_envs, env.dt, down_phase=JUMP_DOWN)
        # -1 = never; step 0 = "had happened before the episode began".
        if event in ("brach", "down"):
            self.scorer.up_step.fill_(0)
        if event == "down":
            self.scorer.brach_step.fill_(0)

    def update(self, env, active: torch.Tensor) -> None:
        task = env.task
        n = env.num_envs
        if self.event == "up":
            phase = torch.full((n,), JUMP_UP, dtype=torch.long)
        elif self.event == "brach":
            phase = torch.where(task.reached, JUMP_DOWN, BRACHIATE)
        else:
            phase = torch.where(task.goal.trigger, JUMP_DOWN, BRACHIATE)
        landed = (task.landed_upright(env) if self.event == "down"
                  else torch.zeros(n, dtype=torch.bool))
        self.scorer.update(phase, task.contacts.hanging, landed, active)

    def success(self) -> torch.Tensor:
        return getattr(self.scorer.outcome(), self.event).clone()


class _Ducking:
    def __init__(self, env) -> None:
        self.scorer = DuckingScorer(env.num_envs)

    def update(self, env, active: torch.Tensor) -> None:
        self.scorer.update(env.task.reached, env.task.touched, active)

    def success(self) -> torch.Tensor:
        return self.scorer.success()


SCORERS: dict[str, Callable] = {
    "jump_up": lambda env: _LadderPhase(env, "up"),
    "brachiate": lambda env: _LadderPhase(env, "brach"),
    "jump_down": lambda env: _LadderPhase(env, "down"),
    "ducking": _Ducking,
}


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
        name = env.task.name
        if name not in SCORERS:
            raise ValueError(f"task {name!r} has no teacher success rule; the levels suite "
                             f"scores {sorted(SCORERS)}")
        n = env.num_envs
        self.scorer = SCORERS[name](env)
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
