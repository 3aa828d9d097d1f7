"""Jump up: from standing behind the first bar, jump and hang from the ladder by both hooks.

Start
    The robot's standing keyframe at (``start_x``, 0), facing +x along the
    ladder, with the paper's initial-state randomization (base x/y, base and
    joint velocities, joint offsets; offsets redrawn where the robot would
    intersect itself, soles put on the floor: ``core.env.standing_start``;
    starts moved clear of the ladder's posts: ``start_clearance``). The
    nominal pose raises the arms, so the first steps lift them overhead.
Command
    Goal = the first bar's centre (x, y); no trigger. The teacher is driven by
    contact targets, not by the goal: the targets are the bar axes themselves.
Nominal pose
    Arms as in the reference hang, legs at the robot's standing default (the
    other ladder tasks also tuck the legs): zero action must stand, or every
    episode starts by collapsing. Distillation maps each teacher's actions into
    the student's action space (``action_space.json`` of the run).
Curriculum
    Ladder height (the default :class:`LadderConfig` curriculum). Success =
    hanging (both hooks at a bar and loaded, no foot in contact) for
    ``success_hang_s`` in a row at some point of the episode: the sim-to-sim
    suite's "Up" (``tasks.brachiation.scoring``), so the curriculum advances on what
    the evaluation scores. Stillness is not part of it: after the jump the body
    swings under the bar (a scripted hang: up to 1.4 m/s), so a still hang is
    too rare to promote on; the hang bonus pays the stable hang.
    Added to the paper's: a start curriculum. The paper's initial base pose spread
    (±0.5 m) around a start 0.35 m behind the bar asks a standing robot to walk
    and hop to the bar before any hang can pay. At level 0 the robot starts at
    ``start_x_easy`` (the raised hooks reach the bar: with zero action both hooks
    touch a level-0 bar in 46 % of the steps, against 6 % from ``start_x``;
    16 envs, no position spread) with ``start_spread_easy``
    of the spread; both move linearly to the paper's values by
    ``start_ramp_level``. With the curriculum off (evaluation: all levels 1) the
    start is the paper's.

Reward block (paper's table, "Task: jump-up"); d_hand = distance of a hook's
cup centre to the nearest bar axis, d_torso = distance of the torso body,
raised by the reference hang's bar-to-torso drop, to the nearest bar axis:

term (weight, per second × dt or per event): definition

- hand_tracking (5, × dt): mean over hooks of exp(-(d_hand / σ)²), σ =
  ``tracking_sigma``.
- torso_tracking (5, × dt): exp(-(d_torso / σ)²).
- progress_hand_l, progress_hand_r, progress_torso (2 each, per event): +1
  per 2 cm of new closest approach (d_hand, d_torso).
- contact_at_bar (2, × dt): hooks in contact (> 1 N) within ``grasp_radius``
  of a bar axis.
- grasp_load (1, × dt): Σ over hooks at a bar of the downward force, divided
  by the robot's weight.
- hold_bonus (1, × dt): 1 while both hooks have been at a bar for ``hold_s``
  (sustained grasp).
- hang_bonus (5, × dt): 1 while hanging (both hooks loaded, feet free) for
  ``hold_s`` with base speed < ``still_speed`` (stable hang).

- fall (−200, per event; NOT in the paper's table): 1 on the step the base drops
  below ``fall_height``. The limit terms cost something every step, while the
  progress events are collected in the first second; without a price on
  falling, a lunge at the bar that collects the progress and falls pays more
  than standing. Ducking carries the same −200 in the paper.

Free lunch (``progress_feet_free_s``, our addition, off by default). The start
has the arms down and the nominal pose raises them, so zero action swings the
hooks ~0.4 m toward the bar in the first 0.3 s: measured on the committed
model_2975 (level 0, 32 envs, 200 steps), zero action collects 205 progress
per episode against the teacher's 215, and 95 % of the teacher's task reward;
the teacher stands on tiptoe with its hooks on the bar. With it > 0, progress
pays only once both feet have been off the floor that long in a row (jumping
or hanging), and what the hooks gain before lowers the reference unpaid. The
streak matters: the arm swing itself lifts the feet for one step (20 ms).

Failures: ``fell`` (base below ``fall_height``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import torch

from sparsetrav.core.env import BalanceAssistConfig
from sparsetrav.core.env.randomization import perturb_initial_state
from sparsetrav.core.env.reward_terms import RewardTermConfig, success_reward, weight_aliases
from sparsetrav.core.env.standing_start import StandingStartProbe, settle_standing_start
from sparsetrav.core.env.streak import extend_streak
from sparsetrav.core.env.success import SuccessConfig
from sparsetrav.core.env.term_env import TermEnv
from sparsetrav.core.env.terminations import TerminationTermConfig
from sparsetrav.tasks.brachiation.base import (
    LadderTask,
    LadderTaskConfig,
    fell_event,
    progress_term,
)
from sparsetrav.tasks.brachiation.geometry import closest_on_bars
from sparsetrav.tasks.brachiation.hang_start import NominalPoseConfig
from sparsetrav.tasks.brachiation.progress import ClosestApproach
from sparsetrav.tasks.brachiation.scoring import UP_HOLD_S
from sparsetrav.tasks.brachiation.start_clearance import clear_of_posts
from sparsetrav.tasks.brachiation.success import hang_held
from sparsetrav.tasks.brachiation.terminations import jump_up_terminations

GRAVITY = 9.81  # [m/s²]
PROGRESS_TERMS = ("progress_hand_l", "progress_hand_r", "progress_torso")


# -- reward terms: fn(env) -> (N,); the task's state is env.task (a JumpUp) -------------
def hand_tracking(env: TermEnv) -> torch.Tensor:
    task = env.task
    d = task.contacts.hand_bar_dist / task.config.tracking_sigma
    return torch.exp(-d**2).mean(dim=1)


def torso_tracking(env: TermEnv) -> torch.Tensor:
    task = env.task
    return torch.exp(-(task.torso_distance(env) / task.config.tracking_sigma) ** 2)


def contact_at_bar(env: TermEnv) -> torch.Tensor:
    return env.task.contacts.hand_at_bar.sum(dim=1).double()


def grasp_load(env: TermEnv) -> torch.Tensor:
    return env.task.contacts.hand_load.sum(dim=1) / env.task.weight


def hold_bonus(env: TermEnv) -> torch.Tensor:
    return env.task.held_for(env.task.grasp_steps, env).double()


def hang_bonus(env: TermEnv) -> torch.Tensor:
    return env.task.held_for(env.task.stable_hang_steps, env).double()


def jump_up_rewards() -> dict[str, RewardTermConfig]:
    """The jump-up block (module docstring), in logging order."""
    return {
        "hand_tracking": RewardTermConfig(hand_tracking, 5.0),
        "torso_tracking": RewardTermConfig(torso_tracking, 5.0),
        **{name: progress_term(k, 2.0) for k, name in enumerate(PROGRESS_TERMS)},
        "contact_at_bar": RewardTermConfig(contact_at_bar, 2.0),
        "grasp_load": RewardTermConfig(grasp_load, 1.0),
        "hold_bonus": RewardTermConfig(hold_bonus, 1.0),
        "hang_bonus": RewardTermConfig(hang_bonus, 5.0),
        # Per event, on the step the robot falls (our addition, see the module docstring).
        "fall": RewardTermConfig(fell_event, -200.0, dt_scaled=False),
        "success": success_reward(),  # once, as the episode ends a success (0: none)
    }


@dataclass(frozen=True)
class JumpUpConfig(LadderTaskConfig):
    #: the flat weight keys of saved run configs: ``fall=W`` is ``rewards.fall.weight=W``
    override_aliases: ClassVar[dict[str, tuple[str, ...]]] = weight_aliases(
        jump_up_rewards(), progress=PROGRESS_TERMS)

    episode_length_s: float = 4.0
    balance_assist: BalanceAssistConfig = field(
        default_factory=lambda: BalanceAssistConfig(enabled=True))
    """Fading upright wrench at low curriculum levels (``core.env.balance_assist``)."""
    nominal: NominalPoseConfig = field(default_factory=lambda: NominalPoseConfig(
        joint_offsets=()))
    start_x: float = -0.35
    """Start position of the base along the ladder, behind the first bar [m] (levels ≥
    ``start_ramp_level``)."""
    start_x_easy: float = -0.2
    """Start position at curriculum level 0 [m] (see the module docstring)."""
    start_spread_easy: float = 0.1
    """Fraction of the initial base-position randomization used at level 0."""
    start_ramp_level: float = 0.5
    """Level from which the start is ``start_x`` with the full spread."""
    tracking_sigma: float = 0.25
    """Width of the hand/torso tracking kernels [m]."""
    hold_s: float = 0.2
    """Contact must last this long to count as sustained grasp / stable hang [s]."""
    still_speed: float = 0.5
    """Base speed below which a hang counts as stable [m/s]."""
    success_hang_s: float = UP_HOLD_S
    """Hanging this long in a row makes the episode a success [s] (the sim-to-sim
    suite's Up, ``tasks.brachiation.scoring.UP_HOLD_S``)."""
    rewards: dict[str, RewardTermConfig] = field(default_factory=jump_up_rewards)
    """The reward block (module docstring); ``rewards.<name>.weight=0`` drops a term."""
    terminations: dict[str, TerminationTermConfig] = field(default_factory=jump_up_terminations)
    """``fell`` (``tasks.brachiation.terminations``); ``terminations.<name>=false`` drops one."""
    success: SuccessConfig = field(default_factory=lambda: SuccessConfig(hang_held))
    """Both hooks held ``success_hang_s`` (``tasks.brachiation.success``)."""
    progress_feet_free_s: float = 0.0
    """> 0: progress pays only once both feet have been free this long in a row [s];
    approach made before moves the closest-approach reference without pay (module
    docstring, "Free lunch"). 0: the paper's progress from the reset distance."""
    post_clearance: float = 0.02
    """A randomized start overlapping a ladder post moves in y until the standing
    robot clears it by this much [m] (:mod:`~sparsetrav.tasks.brachiation.start_clearance`)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        for f in ("tracking_sigma", "hold_s", "still_speed", "success_hang_s",
                  "start_ramp_level"):
            if not getattr(self, f) > 0:
                raise ValueError(f"JumpUpConfig.{f}={getattr(self, f)!r}: must be > 0")
        if not self.progress_feet_free_s >= 0:
            raise ValueError(f"JumpUpConfig.progress_feet_free_s={self.progress_feet_free_s!r}: "
                             "must be >= 0 [s] (0 = off)")
        if not self.post_clearance >= 0:
            raise ValueError(f"JumpUpConfig.post_clearance={self.post_clearance!r}: must be "
                             ">= 0 [m]")
        if not 0.0 <= self.start_spread_easy <= 1.0:
            raise ValueError(f"JumpUpConfig.start_spread_easy={self.start_spread_easy!r}: "
                             "a fraction of the initial base-position spread, in [0, 1]")


class JumpUp(LadderTask):
    name = "jump_up"
    config: JumpUpConfig

    def setup_task(self, env) -> None:
        n = env.num_envs
        self.progress = ClosestApproach(n, 3, self.config.progress_step_m)
        self.grasp_steps = torch.zeros(n, dtype=torch.long)
        self.hang_steps = torch.zeros(n, dtype=torch.long)
        self.stable_hang_steps = torch.zeros(n, dtype=torch.long)
        self.best_hang_steps = torch.zeros(n, dtype=torch.long)
        self.feet_free_steps = torch.zeros(n, dtype=torch.long)
        self.weight = float(env.model.body_subtreemass[env.ids.base]) * GRAVITY
        self.start_probe = StandingStartProbe(env.backend.model_of_env(0), env.ids.base)

    # -- episodes -------------------------------------------------------------------
    def reset(self, env, env_ids: torch.Tensor) -> None:
        self.assign_variants(env, env_ids)
        c = self.config
        qpos = self.stand_qpos.expand(len(env_ids), -1).clone()
        ramp = self.start_ramp(env.curriculum.levels[env_ids]).to(qpos.device)
        qpos[:, 0] += c.start_x_easy + (c.start_x - c.start_x_easy) * ramp
        qvel = torch.zeros(len(env_ids), env.backend.layout.nv, dtype=torch.float64)
        if env.env_cfg.randomization.enabled:
            spread = c.start_spread_easy + (1.0 - c.start_spread_easy) * ramp
            nominal = qpos[:, 7:].clone()
            perturb_initial_state(qpos, qvel, env.env_cfg.randomization.initial_state, env.gen,
                                  position_scale=spread)
            settle_standing_start(qpos, nominal, env.env_cfg.randomization.initial_state,
                                  env.gen, self.start_probe)
            qpos[:, :2] = clear_of_posts(qpos[:, :2], self.ladder.of_env("start_posts")[env_ids],
                                         self.ladder.post_half_size,
                                         self.start_probe.planar_boxes(qpos.cpu()),
                                         c.post_clearance)
        env.backend.set_state(env_ids, qpos, qvel)
        first_bar = self.ladder.of_env("centres")[env_ids, 0, :2]
        self.goal.reset(env_ids, first_bar, bar=torch.zeros(len(env_ids), dtype=torch.long))
        self.observe(env)
        self.begin(env, env_ids)

    def start_ramp(self, levels: torch.Tensor) -> torch.Tensor:
        """(n,) in [0, 1]: how far the start has moved from the easy one to the paper's."""
        return (levels.double() / self.config.start_ramp_level).clamp(0.0, 1.0)

    def begin(self, env, env_ids: torch.Tensor) -> None:
        self.progress.reset(env_ids, self.tracked_distance(env)[env_ids])
        self.grasp_steps[env_ids] = 0
        self.hang_steps[env_ids] = 0
        self.stable_hang_steps[env_ids] = 0
        self.best_hang_steps[env_ids] = 0
        self.feet_free_steps[env_ids] = 0

    def torso_distance(self, env) -> torch.Tensor:
        """(N,) d_torso [m]: where the bar would be if the torso hung from it, to the bars."""
        point = env.backend.xpos[:, env.ids.torso].clone()
        point[:, 2] += self.ref.torso_drop
        d, _, _ = closest_on_bars(point[:, None], self.ladder.of_env("endpoints"),
                                  self.ladder.of_env("valid"))
        return d[:, 0]

    def tracked_distance(self, env) -> torch.Tensor:
        """(N, 3): d_hand left, right, d_torso [m]."""
        return torch.cat([self.contacts.hand_bar_dist, self.torso_distance(env)[:, None]], dim=1)

    def bookkeep(self, env) -> None:
        c = self.contacts
        events = self.progress.update(self.tracked_distance(env))
        self.feet_free_steps = extend_streak(self.feet_free_steps, ~c.foot_contact.any(dim=1))
        if self.config.progress_feet_free_s > 0:
            # The reference moves on regardless: approach made on the floor is never paid.
            self.progress.events = events * self.held_for_s(
                self.feet_free_steps, env, self.config.progress_feet_free_s)[:, None]
        self.grasp_steps = extend_streak(self.grasp_steps, c.hand_at_bar.all(dim=1))
        still = torch.linalg.norm(env.backend.qvel[:, :3], dim=1) < self.config.still_speed
        self.hang_steps = extend_streak(self.hang_steps, c.hanging)
        self.stable_hang_steps = extend_streak(self.stable_hang_steps, c.hanging & still)
        self.best_hang_steps = torch.maximum(self.best_hang_steps, self.hang_steps)

    def held_for(self, steps: torch.Tensor, env) -> torch.Tensor:
        return self.held_for_s(steps, env, self.config.hold_s)

    @staticmethod
    def held_for_s(steps: torch.Tensor, env, seconds: float) -> torch.Tensor:
        return steps.double() * env.dt >= seconds

    def critic_state(self, env) -> torch.Tensor:
        """(N, 3): the current and the best hang streak as fractions of the success hang,
        and how long both feet have been free [s]."""
        need = self.config.success_hang_s / env.dt
        return torch.stack([self.hang_steps / need, self.best_hang_steps / need,
                            self.feet_free_steps * env.dt], dim=1).double()
