"""The ducking task's opt-in gait-shaping terms: core's gait functions
(:mod:`sparsetrav.core.env.gait_rewards`) listed in the reward block at weight 0.

They are ``opt_in`` terms: at weight 0 one is not built, computed, paid or logged
(:func:`sparsetrav.core.env.reward_terms.build_terms`), so the default block and the
committed teachers' per-term sums are unchanged; ``--set task.rewards.<name>.weight=W``
turns one on (``configs/train/ducking_walk.yaml`` turns on a set).

"Moving" for these terms is :func:`far_from_goal`: the base is farther than
``goal_radius`` from the goal (where ``stand_still`` takes over).

    ===============  ===========================================================  =====
    term             definition (core.env.gait_rewards)                           kind
    ===============  ===========================================================  =====
    feet_air_time    Σ_f (t_air − 0.5 s) at each touchdown, while far from goal   rate
    feet_slip        Σ_f ‖v_f,xy‖² of loaded feet [m²/s²]                         rate
    base_orientation sin²(base tilt) (projected gravity xy, squared)              rate
    base_height      (z_base − 0.81 m)² [m²] (the stand keyframe's base: 0.815)   rate
    single_stance    1[exactly one foot loaded], while far from goal             rate
    flight           1[no foot loaded]                                            rate
    ===============  ===========================================================  =====
"""

from __future__ import annotations

import torch

from sparsetrav.core.env import gait_rewards as g
from sparsetrav.core.env.reward_terms import RewardTermConfig
from sparsetrav.core.env.term_env import TermEnv

BASE_HEIGHT_TARGET_M = 0.81  # PM-01 stand keyframe base z: 0.815 m


def far_from_goal(env: TermEnv) -> torch.Tensor:
    """(N,) bool: the base is farther than ``goal_radius`` from the goal (the robot should
    walk)."""
    return env.task.goal_distance(env) > env.task.config.goal_radius


def _off(func, **params) -> RewardTermConfig:
    """An opt-in rate term at weight 0."""
    return RewardTermConfig(func, 0.0, params=params, opt_in=True)


def ducking_gait_rewards() -> dict[str, RewardTermConfig]:
    """The gait terms (module docstring), all opt-in at weight 0 (off)."""
    return {
        "feet_air_time": _off(g.feet_air_time, threshold=0.5, moving=far_from_goal),
        "feet_slip": _off(g.feet_slip),
        "base_orientation": _off(g.base_orientation),
        "base_height": _off(g.base_height, target=BASE_HEIGHT_TARGET_M),
        "single_stance": _off(g.single_stance, moving=far_from_goal),
        "flight": _off(g.flight),
    }


#: the names :func:`ducking_gait_rewards` lists (not built while at weight 0)
GAIT_TERMS = tuple(ducking_gait_rewards())
