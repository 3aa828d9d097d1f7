"""What core's evaluation and distillation read from the ladder tasks (their TaskSpec fields).

Teacher success (the levels suite, :class:`TeacherSuccess`), scored with core's
:class:`~sparsetrav.tasks.brachiation.scoring.TraverseScorer` in the traverse phase
the standalone task is, so a teacher's rate and the sim-to-sim table mean the
same thing; the earlier phases' events are given (the standalone episode starts
where the traverse would be):

* ``jump_up`` — **Up**: hanging (``contacts.hanging``) ``UP_HOLD_S`` in a row.
* ``brachiate`` — **Brach**: the goal reached while hanging with a hook on the goal
  bar (``Brachiate.at_goal_hanging``, latched in the task's ``reached``): the
  traverse's jump-down trigger.
* ``jump_down`` — **Down**: after the trigger, landed upright with the hooks free
  (``landed_upright``) ``DOWN_HOLD_S`` in a row.

The traverse student (:data:`TRAVERSE_STUDENT`): each phase is taught by the
teacher task of the same name. Every ladder task emits the same groups with the
same layout (proprio 300, command 3: goal xy in the base yaw frame and trigger,
privileged 99: 8 bar slots x :data:`BAR_SLOT`, contacts, base velocity, voltage,
thermal), so widths match; the meaning differs in one place: the jump-up teacher
was trained with its goal on the *first* bar, while the traverse's command points
at the final goal bar from the start. :func:`first_bar_goal_command` rebuilds the
jump-up teacher's command from the traverse's privileged group (bar slot 0 = the
first bar). Brachiate (goal bar, trigger 0) and jump-down (the bar hung from, which
in the traverse is the goal bar, trigger 1) read the traverse command unchanged.
"""

from __future__ import annotations

import torch
from tensordict import TensorDict

from sparsetrav.core.plugins import StudentRecipe, TeacherSuccess
from sparsetrav.tasks.brachiation.scoring import TraverseScorer
from sparsetrav.tasks.brachiation.traverse import BRACHIATE, JUMP_DOWN, JUMP_UP, Traverse

BAR_SLOT = 8
"""Privileged numbers per ladder bar slot: endpoints (2 x 3) relative to the base in its
yaw frame, radius, valid (``LadderScene.bar_observation``)."""


class LadderPhaseScorer:
    """One traverse phase of :class:`TraverseScorer` (``event`` up, brach or down), the
    earlier phases' events given."""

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


JUMP_UP_SUCCESS = TeacherSuccess(
    "Up: hanging (both hooks at a bar and loaded, feet free) 0.5 s in a row",
    lambda env: LadderPhaseScorer(env, "up"))
BRACHIATE_SUCCESS = TeacherSuccess(
    "Brach: goal bar reached while hanging, a hook on the goal bar",
    lambda env: LadderPhaseScorer(env, "brach"))
JUMP_DOWN_SUCCESS = TeacherSuccess(
    "Down: after the trigger, landed upright with the hooks free 0.5 s in a row",
    lambda env: LadderPhaseScorer(env, "down"))


def first_bar_goal_command(obs: TensorDict) -> TensorDict:
    """The jump-up teacher's command on ladder observations: goal = centre (x, y) of bar
    slot 0 (the first bar) in the base yaw frame, trigger 0. Other groups are shared."""
    ends = obs["privileged"][:, : 2 * 3].view(-1, 2, 3)
    command = torch.zeros_like(obs["command"])
    command[:, :2] = ends[:, :, :2].mean(dim=1)
    out = obs.copy()
    out["command"] = command
    return out


TRAVERSE_STUDENT = StudentRecipe(
    teachers={phase: phase for phase in Traverse.phases},
    teacher_inputs={Traverse.phases[JUMP_UP]: first_bar_goal_command},
    aux_centerline=True)
