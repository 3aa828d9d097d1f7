"""Jump down: hang from a bar, let go when the trigger comes, land upright under the ladder.

Start
    Hanging by both hooks from a bar chosen per ladder variant (uniform over
    its bars), from the variant's settled hanging start; velocities randomized.
Command
    The planar goal is the hang bar's centre (where to land under); the
    jump-down trigger turns on after a delay drawn from ``trigger_delay_s``.
Curriculum
    Ladder height (the default :class:`LadderConfig` curriculum). Success =
    the stable-landing condition at the episode's end, or with
    ``success_hold_s`` > 0 that condition held that long in a row after the
    trigger (the suite's Down).

Reward block (paper's table, "Task: jump-down"):

term (weight, per second × dt or per event): definition

- landing_contact (5, × dt): number of feet in contact (> 1 N) lying more than
  ``landing_below_bar`` below the hang bar's axis; after the release only.
- root_height (3, × dt): exp(-((z_base - z_stand) / σ)²), σ =
  ``root_height_sigma``, z_stand = base height of the robot's standing
  keyframe; after the release only.
- descent_braking (−0.25, × dt): Σ over feet lower than ``near_ground`` of the
  foot speed [m/s].
- bar_contact_after_release (−1, × dt): hooks with contact > 1 N once
  released (trigger on, and no hook at any bar at some step since).
- heading (−2, × dt): 1 − cos(yaw), misalignment of the base heading to the
  bar row (+x).
- stable_landing (100, per event): 1 at a time-out with both feet in contact,
  no hook contact, base tilt cosine > ``upright_cos``, base within 0.25 m of
  z_stand and slower than 0.5 m/s.
- out_of_bounds (−200, per event): 1 on the step the episode ends with the
  base outside the ladder corridor.

- release_clearance (2, × dt; NOT in the paper's table): after the trigger and
  until the release, mean over hooks of clip((d_hand − grasp_radius) /
  ``release_clearance_m``, 0, 1), d_hand = hook cup to nearest bar axis: a
  gradient toward unhooking. Passive hooks only come off a bar by a deliberate
  lift, and with landing paid only after the release nothing else pays for
  the lift before it happens.
- release_turn (2, × dt; NOT in the paper's table): after the trigger and until
  the release, mean over hooks of acos(|n_plate · a_bar|) / 90°, the angle of
  the hook plate's normal to the axis of the bar it is nearest (0 while the
  plate hangs in the swing plane, 1 edge-on; linear in the angle so that small
  exploratory turns already pay). The paper's hook releases by turning the forearm
  roll ("rotating the hook out of the bar plane"), a 90° turn, i.e. an action
  of ≈ 6 at ``action_scale`` 0.25: random search at the initial std never gets
  there, and no other term pays for the turn before the bar slides out.
- fall (−200, per event; NOT in the paper's table): 1 on the step the base drops
  below ``fall_height`` (as ducking's −200 and our jump-up/brachiate terms: a
  fall must cost more than the limit terms an episode would still pay).

Landing and root height pay only after the release (trigger on, then no hook at
any bar at some step since), which gives the trigger its meaning: before it,
the block pays nothing for leaving the bar. Gated on the trigger alone, the
lowest ladders (1.6 m) would pay both terms to a robot standing under the bar
with its hooks still on it (feet down, upright, at standing height, no
landing). Failures: ``out_of_bounds``; ``fell`` (base below ``fall_height``).

Free lunch (``landing_hooks_free``, our addition, off by default). "Released"
latches on one step with no hook at a bar, so a robot that lets go and hooks
the low bar again, standing under it, is paid as landed: measured on the
committed model_2750 (level 0, 32 envs, 400 steps, mean actions), 49 % of its
landing_contact + root_height reward is paid while a hook carries load (> 1 N
down on a bar). With the switch on, those two terms pay only while no hook
does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import torch

from sparsetrav.core.env import BalanceAssistConfig
from sparsetrav.core.env.proprio import quat_rotate
from sparsetrav.core.env.reward_terms import RewardTermConfig, success_reward, weight_aliases
from sparsetrav.core.env.streak import extend_streak
from sparsetrav.core.env.success import SuccessConfig
from sparsetrav.core.env.term_env import TermEnv
from sparsetrav.core.env.terminations import TerminationTermConfig
from sparsetrav.tasks.brachiation.base import LadderTask, LadderTaskConfig, fell_event
from sparsetrav.tasks.brachiation.geometry import CONTACT_THRESHOLD_N, uprightness, yaw
from sparsetrav.tasks.brachiation.success import landed
from sparsetrav.tasks.brachiation.terminations import jump_down_terminations


# -- reward terms: fn(env) -> (N,); the task's state is env.task (a JumpDown) -----------
def landing_contact(env: TermEnv) -> torch.Tensor:
    task = env.task
    low = task.foot_z(env) < (task.bar_z - task.config.landing_below_bar)[:, None]
    return (task.contacts.foot_contact & low).sum(dim=1).double() * task.landing_paid()


def root_height(env: TermEnv) -> torch.Tensor:
    task = env.task
    err = (env.base_pos[:, 2] - task.stand_height) / task.config.root_height_sigma
    return torch.exp(-err**2) * task.landing_paid()


def descent_braking(env: TermEnv) -> torch.Tensor:
    task = env.task
    speed = torch.linalg.norm(env.body_lin_vel[:, env.ids.foot_bodies], dim=-1)
    return (speed * (task.foot_z(env) < task.config.near_ground)).sum(dim=1)


def release_clearance(env: TermEnv) -> torch.Tensor:
    task = env.task
    gap = task.contacts.hand_bar_dist - task.config.grasp_radius
    free = (gap / task.config.release_clearance_m).clamp(0.0, 1.0).mean(dim=1)
    return free * (task.goal.trigger & ~task.released)


def release_turn(env: TermEnv) -> torch.Tensor:
    task = env.task
    c = task.contacts
    hooks = env.ids.hand_bodies
    normal = torch.zeros(env.num_envs, len(hooks), 3, dtype=torch.float64)
    normal[..., 1] = 1.0  # the hook bodies' y axis is the plate normal (robot model)
    normal = quat_rotate(env.backend.xquat[:, hooks], normal)
    ends = task.ladder.of_env("endpoints")[torch.arange(env.num_envs)[:, None], c.hand_bar]
    axis = torch.nn.functional.normalize(ends[..., 1, :] - ends[..., 0, :], dim=-1)
    # Linear in the turn angle: 1 - |cos| would be flat (θ²/2) where exploration starts.
    cos = (normal * axis).sum(dim=-1).abs().clamp(0.0, 1.0)
    turned = (torch.acos(cos) / (0.5 * math.pi)).mean(dim=1)
    return turned * (task.goal.trigger & ~task.released)


def bar_contact_after_release(env: TermEnv) -> torch.Tensor:
    task = env.task
    return (task.contacts.hand_contact.sum(dim=1) * task.released).double()


def heading(env: TermEnv) -> torch.Tensor:
    return 1.0 - torch.cos(yaw(env.base_quat))


def stable_landing(env: TermEnv) -> torch.Tensor:
    task = env.task
    at_end = (env.episode_length_buf >= env.max_episode_length) & ~env.terminated
    return (at_end & task.landed_upright(env)).double()


def out_of_bounds(env: TermEnv) -> torch.Tensor:
    return env.task.left_bounds.double()

def jump_down_rewards() -> dict[str, RewardTermConfig]:
    """The jump-down block (module docstring), in logging order."""
    return {
        "landing_contact": RewardTermConfig(landing_contact, 5.0),
        "root_height": RewardTermConfig(root_height, 3.0),
        "descent_braking": RewardTermConfig(descent_braking, -0.25),
        "bar_contact_after_release": RewardTermConfig(bar_contact_after_release, -1.0),
        "heading": RewardTermConfig(heading, -2.0),
        "release_clearance": RewardTermConfig(release_clearance, 2.0),
        "release_turn": RewardTermConfig(release_turn, 2.0),
        "stable_landing": RewardTermConfig(stable_landing, 100.0, dt_scaled=False),
        "out_of_bounds": RewardTermConfig(out_of_bounds, -200.0, dt_scaled=False),
        # Per event, on the step the robot falls (our addition, see the module docstring).
        "fall": RewardTermConfig(fell_event, -200.0, dt_scaled=False),
        "success": success_reward(),  # once, as the episode ends a success (0: none)
    }


@dataclass(frozen=True)
class JumpDownConfig(LadderTaskConfig):
    #: the flat weight keys of saved run configs: ``fall=W`` is ``rewards.fall.weight=W``
    override_aliases: ClassVar[dict[str, tuple[str, ...]]] = weight_aliases(
        jump_down_rewards(), out_of_bounds_penalty=("out_of_bounds",))

    episode_length_s: float = 4.0
    balance_assist: BalanceAssistConfig = field(
        default_factory=lambda: BalanceAssistConfig(enabled=True))
    """Fading upright wrench at low curriculum levels (``core.env.balance_assist``)."""
    trigger_delay_s: tuple[float, float] = (0.0, 1.0)
    """Delay of the jump-down trigger after reset [s], uniform."""
    landing_below_bar: float = 0.8
    """A foot contact counts as landing this far below the hang bar's axis [m]."""
    root_height_sigma: float = 0.15
    """Width of the root-height kernel [m]."""
    near_ground: float = 0.15
    """Feet below this height are "near the ground" for descent braking [m]."""
    upright_cos: float = 0.9
    """Cosine of the base tilt above which the robot counts as upright."""
    rewards: dict[str, RewardTermConfig] = field(default_factory=jump_down_rewards)
    """The reward block (module docstring); ``rewards.<name>.weight=0`` drops a term."""
    terminations: dict[str, TerminationTermConfig] = field(
        default_factory=jump_down_terminations)
    """``fell``, ``out_of_bounds`` (``tasks.brachiation.terminations``)."""
    success: SuccessConfig = field(default_factory=lambda: SuccessConfig(landed))
    """Landed upright, held ``success_hold_s`` if > 0 (``tasks.brachiation.success``)."""
    release_clearance_m: float = 0.15
    """Hook-to-bar clearance [m] at which the release_clearance term saturates."""
    landing_hooks_free: bool = False
    """landing_contact and root_height pay only while no hook carries load (> 1 N down on
    a bar; module docstring, "Free lunch"). False: paid after the release as before."""
    success_hold_s: float = 0.0
    """0: success = landed upright at the episode's end. > 0: landed upright after the
    trigger this long in a row at some step (the suite's Down at ``DOWN_HOLD_S``), which
    ``end_on_success`` can end the episode on (landed upright at one instant is a touch
    down, not a landing)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        lo, hi = self.trigger_delay_s
        if not 0.0 <= lo <= hi:
            raise ValueError(f"JumpDownConfig.trigger_delay_s={self.trigger_delay_s!r}: need "
                             "0 <= low <= high [s]")
        if not self.success_hold_s >= 0:
            raise ValueError(f"JumpDownConfig.success_hold_s={self.success_hold_s!r}: must be "
                             ">= 0 [s]")
        for f in ("landing_below_bar", "root_height_sigma", "near_ground",
                  "release_clearance_m"):
            if not getattr(self, f) > 0:
                raise ValueError(f"JumpDownConfig.{f}={getattr(self, f)!r}: must be > 0 [m]")
        if not -1.0 < self.upright_cos < 1.0:
            raise ValueError(f"JumpDownConfig.upright_cos={self.upright_cos!r}: must lie in "
                             "(-1, 1)")


class JumpDown(LadderTask):
    name = "jump_down"
    starts_hanging = True
    config: JumpDownConfig

    def start_bars(self, env) -> torch.Tensor:
        n = self.ladder.num_bars.double()
        u = torch.rand(self.ladder.num_variants, generator=env.gen, dtype=torch.float64)
        return torch.minimum((u * n).long(), self.ladder.num_bars - 1)

    def setup_task(self, env) -> None:
        n = env.num_envs
        self.bar_z = torch.zeros(n, dtype=torch.float64)
        self.released = torch.zeros(n, dtype=torch.bool)
        self.left_bounds = torch.zeros(n, dtype=torch.bool)
        self.landed_steps = torch.zeros(n, dtype=torch.long)
        self.best_landed_steps = torch.zeros(n, dtype=torch.long)
        self.stand_height = float(self.stand_qpos[2])

    # -- episodes -------------------------------------------------------------------
    def reset(self, env, env_ids: torch.Tensor) -> None:
        self.assign_variants(env, env_ids)
        self.write_hanging_start(env, env_ids)
        variants = self.ladder.variant[env_ids]
        bar = self.hang.bar[variants]
        lo, hi = self.config.trigger_delay_s
        delay_s = lo + (hi - lo) * torch.rand(len(env_ids), generator=env.gen,
                                              dtype=torch.float64)
        self.goal.reset(env_ids, self.ladder.centres[variants, bar, :2],
                        trigger_at=torch.round(delay_s / env.dt).long(), bar=bar)
        self.observe(env)
        self.begin(env, env_ids)

    def begin(self, env, env_ids: torch.Tensor) -> None:
        """Start the bookkeeping of ``env_ids``: the hang bar is the one nearest the hooks."""
        c = self.contacts
        bar = c.hand_bar[env_ids, 0]
        self.bar_z[env_ids] = self.ladder.of_env("centres")[env_ids, bar, 2]
        self.released[env_ids] = False
        self.left_bounds[env_ids] = False
        self.landed_steps[env_ids] = 0
        self.best_landed_steps[env_ids] = 0

    def bookkeep(self, env) -> None:
        off_bars = ~self.contacts.hand_at_bar.any(dim=1)
        self.released |= self.goal.trigger & off_bars
        self.left_bounds = self.out_of_bounds(env)
        self.landed_steps = extend_streak(self.landed_steps,
                                          self.goal.trigger & self.landed_upright(env))
        self.best_landed_steps = torch.maximum(self.best_landed_steps, self.landed_steps)

    def critic_state(self, env) -> torch.Tensor:
        """(N, 3): trigger on, released, how long it has stood landed upright [s]."""
        return torch.stack([self.goal.trigger.double(), self.released.double(),
                            self.landed_steps.double() * env.dt], dim=1)

    # -- rewards ----------------------------------------------------------------------
    def foot_z(self, env) -> torch.Tensor:
        return env.backend.xpos[:, env.ids.foot_bodies, 2]

    def landing_paid(self) -> torch.Tensor:
        """(N,) bool: the landing terms pay (released; with ``landing_hooks_free`` also no
        hook carrying load)."""
        if not self.config.landing_hooks_free:
            return self.released
        return self.released & ~(self.contacts.hand_load > CONTACT_THRESHOLD_N).any(dim=1)

    def landed_upright(self, env) -> torch.Tensor:
        """(N,) both feet down, hooks free, upright, at standing height and nearly still."""
        c = self.contacts
        return (c.foot_contact.all(dim=1) & ~c.hand_contact.any(dim=1)
                & (uprightness(env.base_quat) > self.config.upright_cos)
                & ((env.base_pos[:, 2] - self.stand_height).abs() < 0.25)
                & (torch.linalg.norm(env.backend.qvel[:, :3], dim=1) < 0.5))
