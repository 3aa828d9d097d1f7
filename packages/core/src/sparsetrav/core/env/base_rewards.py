"""The shared "Base" reward block of the paper's reward table, for any registered robot.

| term | definition | weight |
|---|---|---|
| undesired_contact | robot bodies other than hands/feet with contact force > 1 N (count) | −2 |
| contact_sliding | hand and foot speed [m/s] while loaded (> 1 N) | −0.1 |
| filter_clipping | clipped joint targets [rad], ankles ×5 (the target filter's penalty) | −0.1 |
| joint_pos_limit | excursion beyond the hard range [rad] | −100 |
| joint_vel_limit | excursion above 0.9 × the velocity limit [rad/s] | −1 |
| joint_torque_limit | commanded (PD) torque beyond the effort limit [N·m] | −1e-3 |
| thermal | arm thermal integrators above 0.8 (summed excess) | −0.1 |
| battery | voltage hinge below 40 V [V] | −0.1 |
| limb_torque_budget | per-limb Σ|τ| above the limb's budget [N·m] | −1e-4 |

The paper gives no limb budgets; ours (:class:`BaseRewardConfig`) sit at about
half of each limb's summed effort limits, where harness currents get large.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from sparsetrav.core.env.rewards import RewardTerm
from sparsetrav.core.env.term_env import TermEnv

CONTACT_THRESHOLD_N = 1.0


@dataclass(frozen=True)
class BaseRewardConfig:
    undesired_contact: float = -2.0
    contact_sliding: float = -0.1
    filter_clipping: float = -0.1
    joint_pos_limit: float = -100.0
    joint_vel_limit: float = -1.0
    joint_torque_limit: float = -1e-3
    thermal: float = -0.1
    battery: float = -0.1
    limb_torque_budget: float = -1e-4
    thermal_threshold: float = 0.8  # integrator level where the penalty starts
    battery_threshold_v: float = 40.0  # [V]
    velocity_limit_fraction: float = 0.9
    leg_budget_nm: float = 250.0  # [N·m] Σ|τ| per leg
    arm_budget_nm: float = 120.0  # [N·m] Σ|τ| per arm
    other_budget_nm: float = 60.0  # [N·m] waist, head


def undesired_contact(env: TermEnv) -> torch.Tensor:
    force = env.body_contact_force[:, env.ids.undesired_bodies]
    return (force > CONTACT_THRESHOLD_N).sum(dim=1).to(torch.float64)


def contact_sliding(env: TermEnv) -> torch.Tensor:
    ids = env.ids.contact_bodies
    loaded = env.body_contact_force[:, ids] > CONTACT_THRESHOLD_N
    speed = torch.linalg.norm(env.body_lin_vel[:, ids], dim=-1)
    return (speed * loaded).sum(dim=1)


def filter_clipping(env: TermEnv) -> torch.Tensor:
    return env.filter_result.penalty


def joint_pos_limit(env: TermEnv) -> torch.Tensor:
    q, j = env.actuated.q, env.pipeline.joints
    return ((q - j.pos_upper).clamp(min=0) + (j.pos_lower - q).clamp(min=0)).sum(dim=1)


def joint_vel_limit(env: TermEnv) -> torch.Tensor:
    limit = env.base_reward_cfg.velocity_limit_fraction * env.pipeline.joints.no_load_speed
    return (env.actuated.qd.abs() - limit).clamp(min=0).sum(dim=1)


def joint_torque_limit(env: TermEnv) -> torch.Tensor:
    excess = env.pipeline.desired_torque.abs() - env.pipeline.joints.effort_limit
    return excess.clamp(min=0).sum(dim=1)


def thermal(env: TermEnv) -> torch.Tensor:
    level = env.pipeline.thermal[:, env.ids.arm_joints]
    return (level - env.base_reward_cfg.thermal_threshold).clamp(min=0).sum(dim=1)


def battery(env: TermEnv) -> torch.Tensor:
    return (env.base_reward_cfg.battery_threshold_v - env.pipeline.voltage).clamp(min=0)


def limb_torque_budget(env: TermEnv) -> torch.Tensor:
    tau = env.pipeline.abs_torque
    total = torch.zeros(env.num_envs, dtype=tau.dtype)
    for joints, budget in env.ids.limb_budgets:
        total += (tau[:, joints].sum(dim=1) - budget).clamp(min=0)
    return total


def base_reward_terms(cfg: BaseRewardConfig) -> list[RewardTerm]:
    fns = (undesired_contact, contact_sliding, filter_clipping, joint_pos_limit, joint_vel_limit,
           joint_torque_limit, thermal, battery, limb_torque_budget)
    return [RewardTerm(fn.__name__, fn, getattr(cfg, fn.__name__)) for fn in fns]
