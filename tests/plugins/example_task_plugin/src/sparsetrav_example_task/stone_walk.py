"""Stone walk: stand among the stepping stones and walk to a goal ahead, the smallest task.

Episode: the robot starts standing (its ``standing`` keyframe) at the origin facing
+x among one of the pool's stepping-stone fields; the goal lies ``goal_ahead``
metres ahead (world +x). Command (N, 2): the goal in the base yaw frame [m].
Privileged (N, 3): the same goal and the base height [m]. One reward term,
``goal_tracking`` = 1 / (1 + d²) per second (d: planar distance to the goal [m]);
one termination, ``base_too_low`` (base z below its ``min_height``). Success: the base
came within ``goal_radius`` of the goal (``reached``, latched over the episode).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import torch

from sparsetrav.core.env.reward_terms import RewardTermConfig, success_reward
from sparsetrav.core.env.success import SuccessConfig
from sparsetrav.core.env.task import Task, TaskConfig
from sparsetrav.core.env.term_env import TermEnv
from sparsetrav.core.env.terminations import TerminationTermConfig
from sparsetrav.core.env.terrain_pool import TerrainPool
from sparsetrav_example_task.plugin import SteppingStones, SteppingStonesConfig


@dataclass(frozen=True)
class StoneWalkConfig(TaskConfig):
    """Lengths in m."""

    episode_length_s: float = 4.0
    terrain_variants: int = 4
    terrain: SteppingStonesConfig = field(default_factory=lambda: SteppingStonesConfig(count=4))
    goal_ahead: float = 1.0  # goal x ahead of the start
    goal_radius: float = 0.3  # planar base distance that counts as reached
    # The reward block as data (core.env.reward_terms): name -> function, weight, flags.
    rewards: dict[str, RewardTermConfig] = field(default_factory=lambda: {
        "goal_tracking": RewardTermConfig(goal_tracking, 1.0),
        "success": success_reward()})  # once, as the episode ends a success (0: none)
    # The terminations as data (core.env.terminations): name -> function, params.
    terminations: dict[str, TerminationTermConfig] = field(default_factory=lambda: {
        "base_too_low": TerminationTermConfig(base_too_low, params={"min_height": 0.3})})
    # The success rule as data (core.env.success): the goal reached, latched.
    success: SuccessConfig = field(default_factory=lambda: SuccessConfig(reached))


def _yaw(quat: torch.Tensor) -> torch.Tensor:
    w, x, y, z = quat.unbind(dim=1)
    return torch.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def goal_tracking(env: TermEnv) -> torch.Tensor:
    d = env.task.goal_distance(env)
    return 1.0 / (1.0 + d * d)


def base_too_low(env: TermEnv, min_height: float) -> torch.Tensor:
    return env.base_pos[:, 2] < min_height


def reached(env: TermEnv) -> torch.Tensor:
    return env.task.reached.clone()


class StoneWalk(Task):
    """Walk to a goal among stepping stones (module docstring)."""

    name = "stone_walk"

    def __init__(self, config: StoneWalkConfig | None = None) -> None:
        super().__init__(config or StoneWalkConfig())

    def build_scene(self, env):
        self.pool = TerrainPool(SteppingStones(self.config.terrain),
                                self.config.terrain_variants, env.np_rng)
        spec = env.robot.build_scene("standing")
        self.pool.add_to(spec)
        return spec

    def setup(self, env) -> None:
        self.pool.bind(env.backend, env.model.geom_pos, env.model.geom_quat)
        self.stand_key = env.robot.scene_keyframes["standing"]
        n = env.num_envs
        self.goal = torch.zeros(n, 2, dtype=torch.float64)
        self.reached = torch.zeros(n, dtype=torch.bool)

    def reset(self, env, env_ids: torch.Tensor) -> None:
        variants = self.pool.variants_for_levels(env.curriculum.levels[env_ids], env.gen)
        self.pool.assign(env.backend, env_ids, variants)
        env.backend.reset(env_ids, keyframe=self.stand_key)
        start = env.backend.qpos[env_ids, :2].to(torch.float64)
        self.goal[env_ids] = start + start.new_tensor([self.config.goal_ahead, 0.0])
        self.reached[env_ids] = False

    def post_physics(self, env) -> None:
        self.reached |= self.goal_distance(env) <= self.config.goal_radius

    def goal_distance(self, env) -> torch.Tensor:
        """(N,) planar base-to-goal distance [m]."""
        return torch.linalg.norm(self.goal - env.base_pos[:, :2], dim=1)

    def command(self, env) -> torch.Tensor:
        rel = self.goal - env.base_pos[:, :2]
        yaw = _yaw(env.base_quat)
        cos, sin = torch.cos(yaw), torch.sin(yaw)
        return torch.stack([cos * rel[:, 0] + sin * rel[:, 1],
                            -sin * rel[:, 0] + cos * rel[:, 1]], dim=1)

    def privileged(self, env) -> torch.Tensor:
        return torch.cat([self.command(env), env.base_pos[:, 2:3]], dim=1)
