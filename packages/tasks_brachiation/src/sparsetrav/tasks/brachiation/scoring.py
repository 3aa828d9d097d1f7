"""Up / Brach / Down / Full of the traverse: the sim-to-sim table's and the ladder
teachers' success, from per-step task states.

A trial is the *first* episode of one env (the env auto-resets afterwards; later
episodes are ignored). The scorer is fed one control step at a time with (N,)
tensors and an ``active`` mask (the env is still in its first episode), so it
can be tested on scripted traces without a simulator.

* **Up**: hanging from a bar — both hooks at a bar and loading it, no foot
  in contact (the task's ``contacts.hanging``) — for ``up_hold_s`` (0.5 s) in a
  row, before the jump-down trigger (phase < jump_down).
* **Brach**: the phase detector entered ``jump_down``, which the traverse task
  does only when the trigger is given: the base reached the goal bar (within
  the brachiate goal radius) *while hanging* with a hook on the goal bar
  (``Brachiate.at_goal_hanging``). Counts only after Up.
* **Down**: after the trigger (phase ``jump_down``), landed upright — both feet
  in contact, no hook contact, base tilt cosine > 0.9, base within 0.25 m of
  standing height, slower than 0.5 m/s (the task's ``landed_upright``) — for
  ``down_hold_s`` (0.5 s) in a row. Counts only after Brach.
* **Full**: Up, Brach and Down, in that order (= Down, given the chaining).

Rates as in the paper's table (its 80 / 100 / 100 / 80 rows): Up and Full are
fractions of all trials; Brach is the fraction of trials with Up, Down the
fraction of trials with Brach (conditional on reaching the phase; None when
no trial reached it). Unconditional counts are reported beside them.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from sparsetrav.core.env.streak import extend_streak

UP_HOLD_S = 0.5
"""Up: hanging this long in a row [s]; the jump-up teacher's success uses the same."""
DOWN_HOLD_S = 0.5
"""Down: landed upright this long in a row [s]."""


@dataclass
class TraverseOutcome:
    """(N,) bool per trial and (N,) long first step of each event (-1: never)."""

    up: torch.Tensor
    brach: torch.Tensor
    down: torch.Tensor
    full: torch.Tensor
    up_step: torch.Tensor
    brach_step: torch.Tensor
    down_step: torch.Tensor
    steps: torch.Tensor

    def rates(self) -> dict:
        n = len(self.up)

        def frac(num: torch.Tensor, den: torch.Tensor):
            k = int(den.sum())
            return None if k == 0 else 100.0 * int((num & den).sum()) / k

        every = torch.ones(n, dtype=torch.bool)
        return {"up": frac(self.up, every), "brach": frac(self.brach, self.up),
                "down": frac(self.down, self.brach), "full": frac(self.full, every),
                "counts": {"trials": n, "up": int(self.up.sum()), "brach": int(self.brach.sum()),
                           "down": int(self.down.sum()), "full": int(self.full.sum())}}

    def per_trial(self) -> list[dict]:
        return [{"up": bool(self.up[i]), "brach": bool(self.brach[i]),
                 "down": bool(self.down[i]), "full": bool(self.full[i]),
                 "up_step": int(self.up_step[i]), "brach_step": int(self.brach_step[i]),
                 "down_step": int(self.down_step[i]), "steps": int(self.steps[i])}
                for i in range(len(self.up))]


class TraverseScorer:
    """Latches Up / Brach / Down per env (definitions: module docstring)."""

    def __init__(self, num_envs: int, dt: float, up_hold_s: float = UP_HOLD_S,
                 down_hold_s: float = DOWN_HOLD_S, down_phase: int = 2) -> None:
        if up_hold_s < 0 or down_hold_s < 0:
            raise ValueError("up_hold_s and down_hold_s are durations [s] >= 0")
        self.up_steps = max(1, round(up_hold_s / dt))
        self.down_steps = max(1, round(down_hold_s / dt))
        self.down_phase = down_phase
        self.step = 0
        z = torch.zeros(num_envs, dtype=torch.long)
        self.hang_run, self.land_run, self.steps = z.clone(), z.clone(), z.clone()
        self.up_step, self.brach_step, self.down_step = (z - 1, z - 1, z - 1)

    def update(self, phase: torch.Tensor, hanging: torch.Tensor, landed: torch.Tensor,
               active: torch.Tensor) -> None:
        """One control step: ``phase`` (N,) long, ``hanging`` / ``landed`` / ``active`` (N,)."""
        after_trigger = phase >= self.down_phase
        self.hang_run = extend_streak(self.hang_run, hanging & active)
        self.land_run = extend_streak(self.land_run, landed & after_trigger & active)
        up_now = (self.up_step < 0) & active & ~after_trigger & (self.hang_run >= self.up_steps)
        self.up_step = torch.where(up_now, self.step, self.up_step)
        brach_now = ((self.brach_step < 0) & (self.up_step >= 0) & active & after_trigger)
        self.brach_step = torch.where(brach_now, self.step, self.brach_step)
        down_now = ((self.down_step < 0) & (self.brach_step >= 0) & active
                    & (self.land_run >= self.down_steps))
        self.down_step = torch.where(down_now, self.step, self.down_step)
        self.steps += active.long()
        self.step += 1

    def outcome(self) -> TraverseOutcome:
        up, brach, down = self.up_step >= 0, self.brach_step >= 0, self.down_step >= 0
        return TraverseOutcome(up=up, brach=brach, down=down, full=up & brach & down,
                               up_step=self.up_step.clone(), brach_step=self.brach_step.clone(),
                               down_step=self.down_step.clone(), steps=self.steps.clone())
