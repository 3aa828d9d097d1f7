"""The ducking success: the sim-to-sim table's and the ducking teacher's, per trial.

A trial is the *first* episode of one env. **Success**: the base came within the
task's goal radius of the goal and no upper-body body touched an obstacle during
the whole first episode (the task's ``reached`` and ``touched``, read at the
episode's last step). Configurations whose clearance is below the table's
``min_fit_clearance`` are not run (:mod:`sparsetrav.tasks.ducking.suite_part`).
"""

from __future__ import annotations

import torch


class DuckingScorer:
    """Keeps each env's ``reached`` / ``touched`` of its last active step."""

    def __init__(self, num_envs: int) -> None:
        self.reached = torch.zeros(num_envs, dtype=torch.bool)
        self.touched = torch.zeros(num_envs, dtype=torch.bool)
        self.steps = torch.zeros(num_envs, dtype=torch.long)

    def update(self, reached: torch.Tensor, touched: torch.Tensor, active: torch.Tensor) -> None:
        self.reached = torch.where(active, reached, self.reached)
        self.touched = torch.where(active, touched, self.touched)
        self.steps += active.long()

    def success(self) -> torch.Tensor:
        return self.reached & ~self.touched

    def summary(self) -> dict:
        n, ok = len(self.reached), self.success()
        return {"success": 100.0 * int(ok.sum()) / n,
                "counts": {"trials": n, "success": int(ok.sum()),
                           "reached": int(self.reached.sum()),
                           "touched": int(self.touched.sum())},
                "per_trial": [{"success": bool(ok[i]), "reached": bool(self.reached[i]),
                               "touched": bool(self.touched[i]), "steps": int(self.steps[i])}
                              for i in range(n)]}
