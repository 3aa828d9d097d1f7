"""Per-env curriculum levels in [0, 1], moved by each env's episode outcomes.

The level is what terrains sample at (``TerrainPool.variants_for_levels``): the
paper raises ladder height for jump-up/-down and bar spacing (up) and width
(down) for brachiation as the policy succeeds.

The rule is the task's config data (``TaskConfig.curriculum``, ``--set
task.curriculum.<field>=V``); a run's ``env.curriculum.<field>=V`` changes one field of it.
What a level sets is the task's own (its terrain's and start's curriculum fields).

Two rules (``CurriculumConfig.rule``):

* ``step``: every finished episode moves its env, ``+step_up`` on a success,
  ``-step_down`` on a failure (time-outs move nothing). The level drifts up
  only while success / failure > step_down / step_up (1/2 by default, ~33 %
  success where time-outs are rare): a teacher at 21 % success slides back.
* ``windowed``: each env keeps its last ``window`` episode outcomes (success
  or not; time-outs count as not). Once the window is full, a success rate
  above ``promote_above`` moves the level up by ``level_step``, one below
  ``demote_below`` down by ``level_step``, and either move empties the window,
  so the next decision is about the new level only. Rates in between keep the
  level and the window slides on.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

RULES = ("step", "windowed")


@dataclass(frozen=True)
class CurriculumConfig:
    enabled: bool = True
    initial_level: float = 0.0  # level every env starts at, in [0, 1]
    rule: str = "step"  # "step" or "windowed" (module docstring)
    step_up: float = 0.1  # step rule: level gained after a successful episode
    step_down: float = 0.05  # step rule: level lost after a failed episode (time-outs: neither)
    window: int = 10  # windowed rule: episodes per env the success rate is taken over
    promote_above: float = 0.7  # windowed rule: promote when the window's rate is above this
    demote_below: float = 0.3  # windowed rule: demote when it is below this
    # Windowed rule: one move. 1/7 is one terrain level of an 8-level pool (linspace(0, 1, 8)).
    level_step: float = 1.0 / 7.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.initial_level <= 1.0:
            raise ValueError(f"curriculum.initial_level={self.initial_level}: must be in [0, 1]")
        if self.step_up < 0 or self.step_down < 0:
            raise ValueError("curriculum.step_up/step_down must be >= 0")
        if self.rule not in RULES:
            raise ValueError(f"curriculum.rule={self.rule!r}: choose one of {RULES}")
        if self.window < 1:
            raise ValueError(f"curriculum.window={self.window}: need at least one episode")
        if not 0.0 <= self.demote_below <= self.promote_above <= 1.0:
            raise ValueError(f"curriculum: need 0 <= demote_below ({self.demote_below}) <= "
                             f"promote_above ({self.promote_above}) <= 1")
        if not 0.0 < self.level_step <= 1.0:
            raise ValueError(f"curriculum.level_step={self.level_step}: must be in (0, 1]")


class LevelCurriculum:
    """Attributes: levels (N,) float in [0, 1]; for the windowed rule, outcomes (N, window)
    bool (a ring per env), count (N,) long episodes in each window, head (N,) long the
    ring's next slot."""

    def __init__(self, cfg: CurriculumConfig, num_envs: int, device="cpu") -> None:
        self.cfg = cfg
        self.levels = torch.full((num_envs,), cfg.initial_level if cfg.enabled else 1.0,
                                 device=device, dtype=torch.float64)
        if cfg.rule == "windowed":
            self.outcomes = torch.zeros(num_envs, cfg.window, dtype=torch.bool, device=device)
            self.count = torch.zeros(num_envs, dtype=torch.long, device=device)
            self.head = torch.zeros(num_envs, dtype=torch.long, device=device)

    def update(self, env_ids: torch.Tensor, success: torch.Tensor, failure: torch.Tensor) -> None:
        """Move the levels of the envs whose episodes just finished (``env_ids``)."""
        if not self.cfg.enabled or len(env_ids) == 0:
            return
        if self.cfg.rule == "windowed":
            self._windowed(env_ids, success)
            return
        delta = success.double() * self.cfg.step_up - failure.double() * self.cfg.step_down
        self.levels[env_ids] = (self.levels[env_ids] + delta).clamp(0.0, 1.0)

    def _windowed(self, env_ids: torch.Tensor, success: torch.Tensor) -> None:
        cfg = self.cfg
        self.outcomes[env_ids, self.head[env_ids]] = success.to(torch.bool)
        self.head[env_ids] = (self.head[env_ids] + 1) % cfg.window
        self.count[env_ids] = (self.count[env_ids] + 1).clamp(max=cfg.window)
        full = self.count[env_ids] == cfg.window
        rate = self.outcomes[env_ids].double().mean(dim=1)
        up = full & (rate > cfg.promote_above)
        down = full & (rate < cfg.demote_below)
        delta = (up.double() - down.double()) * cfg.level_step
        self.levels[env_ids] = (self.levels[env_ids] + delta).clamp(0.0, 1.0)
        moved = env_ids[up | down]
        self.outcomes[moved] = False
        self.count[moved] = 0
        self.head[moved] = 0
