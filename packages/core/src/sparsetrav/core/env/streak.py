"""Streaks: how many control steps in a row a per-env condition has held.

Holds, hangs and landings are all judged by streaks ("hanging 0.5 s in a row"),
in the tasks' rewards and success and in the sim-to-sim suite's scoring; they
count them with this one rule so the two cannot drift apart.
"""

from __future__ import annotations

import torch


def extend_streak(streak: torch.Tensor, holds: torch.Tensor) -> torch.Tensor:
    """(N,) long: ``streak + 1`` where ``holds`` (N,) bool is true this step, else 0."""
    return torch.where(holds, streak + 1, 0)
