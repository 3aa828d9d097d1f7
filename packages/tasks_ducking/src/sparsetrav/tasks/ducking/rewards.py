"""The ducking task's reward block, declared as its config's ``rewards``
(:mod:`sparsetrav.core.env.reward_terms`); the table of terms is the task's docstring
(:mod:`sparsetrav.tasks.ducking.ducking`). Each term is ``fn(env) -> (N,)`` and reads
the task's shared quantities (goal distance, heading error, contacts, falls).
"""

from __future__ import annotations

import torch

from sparsetrav.core.env.reward_terms import RewardTermConfig, success_reward
from sparsetrav.core.env.term_env import TermEnv
from sparsetrav.tasks.ducking.gait import ducking_gait_rewards


def goal_tracking(env: TermEnv, sigma: float) -> torch.Tensor:
    """1 / (1 + d² / σ), σ = ``sigma`` [m²]."""
    d = env.task.goal_distance(env)
    return 1.0 / (1.0 + d * d / sigma)


def progress(env: TermEnv) -> torch.Tensor:
    return env.task.progress_steps


def heading(env: TermEnv) -> torch.Tensor:
    task = env.task
    far = task.goal_distance(env) > task.config.goal_radius
    return task.heading_error(env).abs() * far


def stand_still(env: TermEnv) -> torch.Tensor:
    near = env.task.goal_distance(env) <= env.task.config.goal_radius
    return torch.linalg.norm(env.backend.qvel[:, :2], dim=1) * near


def overhead_contact(env: TermEnv) -> torch.Tensor:
    return env.task.overhead_contacts(env).sum(dim=1).to(torch.float64)


def fall(env: TermEnv) -> torch.Tensor:
    return env.task.fell.to(torch.float64)


def ducking_rewards() -> dict[str, RewardTermConfig]:
    """The ducking block (module docstring), in logging order."""
    return {
        "goal_tracking": RewardTermConfig(goal_tracking, 10.0, params={"sigma": 0.3}),
        "heading": RewardTermConfig(heading, -0.5),
        "stand_still": RewardTermConfig(stand_still, -1.0),
        "overhead_contact": RewardTermConfig(overhead_contact, -5.0),
        "progress": RewardTermConfig(progress, 3.0, dt_scaled=False, forfeit_on_failure=True),
        "fall": RewardTermConfig(fall, -200.0, dt_scaled=False),
        **ducking_gait_rewards(),  # opt-in gait shaping, weight 0 (sparsetrav.tasks.ducking.gait)
        "success": success_reward(),  # once, as the episode ends a success (0: none)
    }
