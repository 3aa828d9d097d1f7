"""The student's command (paper, "Policy Architecture"): a planar goal and a jump-down trigger.

Every ladder task issues the same 3-vector so teachers and the student share
one command layout: the goal's (x, y) relative to the base in the base's yaw
frame [m], and the trigger (0 or 1).
"""

from __future__ import annotations

import torch

from sparsetrav.core.policy.observation import goal_command

COMMAND_DIM = 3
COMMAND_LAYOUT = tuple({"name": n, "size": 1} for n in ("goal_x", "goal_y", "trigger"))
"""The command fields, as the exported metadata's ``observation.command`` lists them."""


class GoalCommand:
    """Attributes: goal_xy (N, 2) world [m]; bar (N,) long, the ladder bar whose centre the
    goal is (-1: a goal not given as a bar; the command itself is only ``goal_xy``);
    trigger (N,) bool; trigger_at (N,) long, the episode step at which the trigger turns
    on (a large value: never)."""

    NEVER = 2**62

    def __init__(self, num_envs: int) -> None:
        self.goal_xy = torch.zeros(num_envs, 2, dtype=torch.float64)
        self.bar = torch.full((num_envs,), -1, dtype=torch.long)
        self.trigger = torch.zeros(num_envs, dtype=torch.bool)
        self.trigger_at = torch.full((num_envs,), self.NEVER, dtype=torch.long)

    def reset(self, env_ids: torch.Tensor, goal_xy: torch.Tensor,
              trigger_at: torch.Tensor | None = None, bar: torch.Tensor | None = None) -> None:
        self.goal_xy[env_ids] = goal_xy.to(self.goal_xy.dtype)
        self.bar[env_ids] = -1 if bar is None else bar
        self.trigger[env_ids] = False
        self.trigger_at[env_ids] = self.NEVER if trigger_at is None else trigger_at

    def update(self, env) -> None:
        """Turn on triggers that fell due this step (they stay on until reset)."""
        self.trigger |= env.episode_length_buf >= self.trigger_at

    def distance_xy(self, points: torch.Tensor) -> torch.Tensor:
        """Planar distance [m] of points (N, P, 3) or (N, 3) to the goal."""
        goal = self.goal_xy if points.dim() == 2 else self.goal_xy[:, None]
        return torch.linalg.norm(points[..., :2] - goal, dim=-1)

    def observation(self, env) -> torch.Tensor:
        """(N, 3) goal x, y in the base yaw frame [m] and the trigger: the formula a deploy
        loop uses too (one code path, ``sparsetrav.core.policy.observation``)."""
        return goal_command(COMMAND_LAYOUT, self.goal_xy, env.base_pos, env.base_quat,
                            self.trigger)
