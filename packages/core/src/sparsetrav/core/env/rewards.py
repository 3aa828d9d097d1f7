"""Reward terms as small named functions, weighted from config and logged per episode.

A term is ``fn(env) -> (N,)``; the manager multiplies by its weight (and by the
control step ``dt`` for rate-like terms, so weights read as "per second" and do
not change with the control rate), sums, and keeps per-episode sums per term
for the logs. Event terms (termination penalties, one-off bonuses, progress
counts) set ``dt_scaled=False``: their weight is what one event is worth.

Forfeit on failure. A term marked ``forfeit_on_failure`` (the dense progress
counts) is handed back when its episode ends in a failure: the step that fails
also pays ``forfeit`` = minus what those terms earned since the reset. Progress
is re-earned after every reset, so without this a policy that lunges at the
goal and falls collects the progress, pays the fall once, and starts again;
with γ = 0.99 at 50 Hz a fall a second later is discounted to about half, so
progress of 130–250 per episode outweighs a −200 fall. With the forfeit,
progress only counts if the robot is still up at the end.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch

from sparsetrav.core.env.term_env import TermEnv

RewardFn = Callable[[TermEnv], torch.Tensor]


@dataclass(frozen=True)
class RewardTerm:
    name: str
    fn: RewardFn
    weight: float
    dt_scaled: bool = True
    forfeit_on_failure: bool = False

    def __post_init__(self) -> None:
        if not self.name.isidentifier():
            raise ValueError(f"reward term name {self.name!r}: use an identifier (it is logged)")


class RewardManager:
    """Weighted sum of terms, with per-episode sums per term.

    Attributes:
        step_terms: (N, T) weighted value of each term at the last step.
        episode_sums: (N, T) sums since each env's last reset.
    """

    def __init__(self, terms: list[RewardTerm], num_envs: int, dt: float,
                 device: torch.device | str = "cpu") -> None:
        names = [t.name for t in terms]
        dupes = sorted({n for n in names if names.count(n) > 1})
        if dupes:
            raise ValueError(f"reward terms named twice: {dupes}")
        self.terms = [t for t in terms if t.weight != 0.0]
        if "forfeit" in names:
            raise ValueError("reward term name 'forfeit' is the manager's own; rename the term")
        self.names = [t.name for t in self.terms]
        self.forfeited = torch.tensor([t.forfeit_on_failure for t in self.terms], device=device)
        if self.forfeited.any():
            self.names.append("forfeit")
        self.dt = dt
        n = len(self.names)
        self.step_terms = torch.zeros(num_envs, n, device=device)
        self.episode_sums = torch.zeros(num_envs, n, device=device)

    def compute(self, env, failed: torch.Tensor | None = None,
                void: torch.Tensor | None = None) -> torch.Tensor:
        """Weighted sum (N,) of this step; ``failed`` (N,) bool marks episodes ending in a
        failure now (they forfeit their ``forfeit_on_failure`` terms); ``void`` (N,) bool
        marks envs whose step is not physics (diverged): their terms are zero, in the sum
        and in the episode logs."""
        for i, term in enumerate(self.terms):
            value = term.fn(env)
            if value.shape != self.step_terms.shape[:1]:
                raise ValueError(f"reward term {term.name!r} returned shape {tuple(value.shape)};"
                                 f" expected ({self.step_terms.shape[0]},)")
            scale = term.weight * (self.dt if term.dt_scaled else 1.0)
            self.step_terms[:, i] = value.to(self.step_terms.dtype) * scale
        if void is not None:
            self.step_terms[void] = 0.0
        if self.forfeited.any():
            k = len(self.terms)
            earned = (self.episode_sums[:, :k] + self.step_terms[:, :k])[:, self.forfeited]
            lost = failed if failed is not None else torch.zeros_like(earned[:, 0], dtype=bool)
            self.step_terms[:, k] = -earned.sum(dim=1) * lost
        self.episode_sums += self.step_terms
        return self.step_terms.sum(dim=1)

    def at_stake(self) -> torch.Tensor:
        """(N,) what the ``forfeit_on_failure`` terms have earned since each reset."""
        if not self.forfeited.any():
            return torch.zeros(self.episode_sums.shape[0], device=self.episode_sums.device)
        return self.episode_sums[:, :len(self.terms)][:, self.forfeited].sum(dim=1)

    def pop_episode_logs(self, env_ids: torch.Tensor, episode_seconds: torch.Tensor) -> dict:
        """Mean per-second episode reward of each term over ``env_ids``; resets their sums."""
        logs = {}
        if len(env_ids):
            seconds = episode_seconds[env_ids].clamp(min=self.dt)
            for i, name in enumerate(self.names):
                logs[f"Episode_Reward/{name}"] = (self.episode_sums[env_ids, i] / seconds).mean()
        self.episode_sums[env_ids] = 0.0
        return logs


def ended_in_success(env: TermEnv) -> torch.Tensor:
    """(N,) 1.0 on the step an episode ends as a success (``env.ended_in_success``)."""
    return env.ended_in_success.to(torch.float64)

