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

The block is data: :func:`base_reward_block` is the env config's ordered
``rewards`` (``name -> RewardTermConfig``), so ``--set env.rewards.thermal.weight=0``
drops a term and ``env.rewards.thermal.params.threshold=0.7`` moves a threshold. The
paper gives no limb budgets; ours (``limb_torque_budget``'s params) sit at about half
of each limb's summed effort limits, where harness currents get large.
"""

from __future__ import annotations

import torch

from sparsetrav.core.env.reward_terms import RewardTermConfig
from sparsetrav.core.env.term_env import TermEnv

CONTACT_THRESHOLD_N = 1.0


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


def joint_vel_limit(env: TermEnv, fraction: float) -> torch.Tensor:
    limit = fraction * env.pipeline.joints.no_load_speed
    return (env.actuated.qd.abs() - limit).clamp(min=0).sum(dim=1)


def joint_torque_limit(env: TermEnv) -> torch.Tensor:
    excess = env.pipeline.desired_torque.abs() - env.pipeline.joints.effort_limit
    return excess.clamp(min=0).sum(dim=1)


def thermal(env: TermEnv, threshold: float) -> torch.Tensor:
    level = env.pipeline.thermal[:, env.ids.arm_joints]
    return (level - threshold).clamp(min=0).sum(dim=1)


def battery(env: TermEnv, threshold_v: float) -> torch.Tensor:
    return (threshold_v - env.pipeline.voltage).clamp(min=0)


def limb_budget(limb: str, leg_nm: float, arm_nm: float, other_nm: float) -> float:
    """[N·m] the Σ|τ| budget of the robot limb named ``limb`` (legs, arms, the rest)."""
    return leg_nm if "leg" in limb else arm_nm if "arm" in limb else other_nm


def limb_torque_budget(env: TermEnv, leg_nm: float, arm_nm: float,
                       other_nm: float) -> torch.Tensor:
    tau = env.pipeline.abs_torque
    total = torch.zeros(env.num_envs, dtype=tau.dtype)
    for limb, joints in env.ids.limb_joints:
        budget = limb_budget(limb, leg_nm, arm_nm, other_nm)
        total += (tau[:, joints].sum(dim=1) - budget).clamp(min=0)
    return total


def base_reward_block() -> dict[str, RewardTermConfig]:
    """The base block as the env config's ``rewards`` (the table above, in its order)."""
    return {
        "undesired_contact": RewardTermConfig(undesired_contact, -2.0),
        "contact_sliding": RewardTermConfig(contact_sliding, -0.1),
        "filter_clipping": RewardTermConfig(filter_clipping, -0.1),
        "joint_pos_limit": RewardTermConfig(joint_pos_limit, -100.0),
        "joint_vel_limit": RewardTermConfig(joint_vel_limit, -1.0, params={"fraction": 0.9}),
        "joint_torque_limit": RewardTermConfig(joint_torque_limit, -1e-3),
        # integrator level where the penalty starts
        "thermal": RewardTermConfig(thermal, -0.1, params={"threshold": 0.8}),
        "battery": RewardTermConfig(battery, -0.1, params={"threshold_v": 40.0}),  # [V]
        # [N·m] Σ|τ| per leg, per arm, for the rest (waist, head)
        "limb_torque_budget": RewardTermConfig(
            limb_torque_budget, -1e-4,
            params={"leg_nm": 250.0, "arm_nm": 120.0, "other_nm": 60.0}),
    }


#: The base block's retired flat keys (``env.rewards.thermal_threshold=0.7``, relative to
#: the env config) and the params they set; ``env.rewards.<term>=W`` still sets a weight.
BASE_REWARD_ALIASES: dict[str, tuple[str, ...]] = {
    "rewards.thermal_threshold": ("rewards.thermal.params.threshold",),
    "rewards.battery_threshold_v": ("rewards.battery.params.threshold_v",),
    "rewards.velocity_limit_fraction": ("rewards.joint_vel_limit.params.fraction",),
    "rewards.leg_budget_nm": ("rewards.limb_torque_budget.params.leg_nm",),
    "rewards.arm_budget_nm": ("rewards.limb_torque_budget.params.arm_nm",),
    "rewards.other_budget_nm": ("rewards.limb_torque_budget.params.other_nm",),
}
