"""Brachiate: hang from the first bar, swing along the ladder to a planar goal.

Start
    Hanging from bar 0 by both hooks: the variant's settled hanging start
    (:mod:`~sparsetrav.tasks.brachiation.hang_start`), base and joint velocities
    randomized (positions would unseat the hooks). ``start_modes`` adds starts
    hanging from a bar along the ladder, or with one hook on bar k and the other
    on bar k+1 (:mod:`~sparsetrav.tasks.brachiation.start_modes`); the default is
    bar 0 only.
Command
    A planar goal: the centre (x, y) of a bar drawn uniformly from bars
    ``1 .. 1 + round(ℓ·(n − 3))`` at each reset (ℓ = the env's curriculum
    level, n bars; so ``1 .. n-2`` from level 1); the trigger stays 0. From a
    start bar k the same rule counts from k (``start_modes.draw_goal_bars``).
Curriculum
    Bar spacing up and bar width down (:data:`BRACHIATION_LADDER`); success =
    the base came within ``goal_radius`` of the goal while hanging (both hooks
    loaded, feet free) with a hook on the goal bar, at some step of the
    episode: the sim-to-sim suite's "Brach" (the traverse task's jump-down
    trigger). The hook on the goal bar is what makes it a reach: at level 0 the
    bars are 0.25-0.30 m apart, so a base swung 0.10-0.15 m forward under bar 0
    is already within the radius. The goal's distance in bars also grows with
    the level (``goal_curriculum``; our addition): at level 0 the goal is the
    next bar, one swing away. With goals up to six bars from the start no
    success, hence no promotion, is possible before the policy can swing
    several bars.

Reward block (paper's table, "Task: brachiation"). The paper defers to AME-2's
position-conditioned formulation; what we use:

term (weight, per second × dt or per event): definition

- goal_tracking (10, × dt): 1 / (1 + d_xy² / 0.3), d_xy = planar base-goal
  distance [m].
- progress_base (5, per event): +1 per 2 cm of new closest planar approach of
  the base to the goal.
- progress_hand_l, progress_hand_r (5 each, per event): +1 per 2 cm of new
  closest approach of each hook's cup line to a seat on the *goal bar*: the 3-D
  distance to the bar's axis beyond the cup offset, 0 once seated
  (:meth:`Brachiate.hook_to_goal_bar`), not the planar distance to the bar's
  centre: that stops falling at the hook's lateral offset (~0.2 m) and pays
  nothing for lowering the hook onto the bar, while the goal counts only
  while hanging by both hooks.
- stagnation (−200, per event): 1 on the step the episode ends by stagnation.
- fall (−400, per event; NOT in the paper's table): 1 on the step the robot drops
  off. With progress paid only while a hook holds a bar, flinging the hooks at
  the goal and dropping off earns nothing. Dropping off costs twice what
  stagnating costs: at −200 each, hanging still until stagnation and flinging
  the hooks end the same; a hook held must be worth more than a hook thrown.

Free lunch (``hand_progress="trailing"``, our addition; the default "each"
is the above). Each hook earns its own approach, so the leading hook's swing
to the goal bar pays half of the hand progress whether or not the trailing
one ever follows: measured on the committed model_4350 (level 0, 32 envs, 500
steps, mean actions) it swings on the left hook (right progress 0.23 per step,
left 0.02; the success is a straddle) and its failed episodes (26 of 40,
mostly stagnation) collect 129 of gross progress each against 143 in its
successes. "trailing" pays only the approach of the hook farther from the goal
bar: nothing until the first hook is across and the second lets go, and the
base then ends under the goal bar rather than between two bars. The base's
approach is paid during a one-handed swing too; ``progress_both_hooks`` pays
progress only while both hooks are at a bar. Both on, same rollout: failed
episodes collect 51 (hand 3, base 48), successes 69 (hand 5, base 65).

Goal tracking is dense and always on (no time gate); progress counts from
the reset distance (:mod:`~sparsetrav.tasks.brachiation.progress`).
Stagnation: no point (base or either hand) has gained a progress step for
``stagnation_s`` while the base is farther than ``goal_radius`` from the goal,
before the goal was reached: once there, no approach is left to gain, and a
stagnation after the goal would be a failure that erases the success (an
episode that ends in a failure is no success).
Failures: ``stagnation``; ``fell`` (base below ``fall_height``, or a foot on
something while neither hook touches a bar: dropped off).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import torch

from sparsetrav.core.env.reward_terms import RewardTermConfig, success_reward, weight_aliases
from sparsetrav.core.env.success import SuccessConfig
from sparsetrav.core.env.term_env import TermEnv
from sparsetrav.core.env.terminations import TerminationTermConfig
from sparsetrav.tasks.brachiation.base import LadderTask, LadderTaskConfig, progress_term
from sparsetrav.tasks.brachiation.geometry import closest_on_bars
from sparsetrav.tasks.brachiation.progress import ClosestApproach
from sparsetrav.tasks.brachiation.start_modes import (
    DEFAULT_START_MODES,
    START_MODES,
    check_start_modes,
    draw_goal_bars,
    draw_modes,
    draw_start_bars,
    draw_straddles,
    mode_probabilities,
    settle_bar_starts,
)
from sparsetrav.tasks.brachiation.straddle_start import settle_straddle_starts
from sparsetrav.tasks.brachiation.success import goal_reached
from sparsetrav.tasks.brachiation.terminations import brachiate_terminations
from sparsetrav.tasks.brachiation.terrain.ladder import BRACHIATION_LADDER, LadderConfig

HAND_PROGRESS = ("each", "trailing")
#: the hand progress terms each ``hand_progress`` pays (progress columns: base, then the
#: hooks: left, right, or with "trailing" the trailing hook, then the leading one)
HAND_TERMS = {"each": ("progress_hand_l", "progress_hand_r"),
              "trailing": ("progress_hand_trailing",)}
PROGRESS_TERMS = ("progress_base", "progress_hand_l", "progress_hand_r",
                  "progress_hand_trailing")


# -- reward terms: fn(env) -> (N,); the task's state is env.task (a Brachiate) ----------
def goal_tracking(env: TermEnv) -> torch.Tensor:
    d = env.task.goal.distance_xy(env.base_pos)
    return 1.0 / (1.0 + d**2 / env.task.config.goal_tracking_scale)


def stagnation(env: TermEnv) -> torch.Tensor:
    return env.task.stagnated.double()


def dropped_event(env: TermEnv) -> torch.Tensor:
    """(N,) 1.0 on the step the robot drops off (``env.task.dropped``)."""
    return env.task.dropped(env).double()


def brachiate_rewards() -> dict[str, RewardTermConfig]:
    """The brachiation block (module docstring), in logging order."""
    return {
        "goal_tracking": RewardTermConfig(goal_tracking, 10.0),
        "progress_base": progress_term(0, 5.0),
        "progress_hand_l": progress_term(1, 5.0),
        "progress_hand_r": progress_term(2, 5.0),
        # The leading hook (column 2 under "trailing") pays nothing.
        "progress_hand_trailing": progress_term(1, 5.0),
        "stagnation": RewardTermConfig(stagnation, -200.0, dt_scaled=False),
        # Per event, on the step the robot drops off (our addition, module docstring).
        "fall": RewardTermConfig(dropped_event, -400.0, dt_scaled=False),
        "success": success_reward(),  # once, as the episode ends a success (0: none)
    }


@dataclass(frozen=True)
class BrachiateConfig(LadderTaskConfig):
    #: the flat weight keys of saved run configs: ``fall=W`` is ``rewards.fall.weight=W``
    #: ``stagnation_s=V`` is the ``stagnation`` termination's seconds
    override_aliases: ClassVar[dict[str, tuple[str, ...]]] = {
        **weight_aliases(brachiate_rewards(), progress=PROGRESS_TERMS),
        "stagnation_s": ("terminations.stagnation.params.seconds",)}

    episode_length_s: float = 10.0
    ladder: LadderConfig = field(default_factory=lambda: BRACHIATION_LADDER)
    goal_radius: float = 0.15
    """Goal reached: planar base-goal distance below this [m]."""
    goal_tracking_scale: float = 0.3
    """d² scale of the goal-tracking kernel [m²] (paper: 0.3)."""
    goal_curriculum: bool = True
    """Goal bars farther along the ladder as the curriculum level rises (False: any bar)."""
    progress_both_hooks: bool = False
    """Progress pays only while both hooks are at a bar (False: while either is), so the
    approach of a swing counts once it ends on a bar (module docstring, "Free lunch")."""
    hand_progress: str = "each"
    """"each": progress_hand_l and progress_hand_r pay each hook's approach to the goal
    bar; "trailing": one term, progress_hand_trailing, pays the approach of the hook
    farther from it (module docstring, "Free lunch")."""
    start_modes: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_START_MODES))
    """Relative weight of each start mode (:mod:`~sparsetrav.tasks.brachiation.start_modes`):
    "bar0" hangs from the first bar, "mid_ladder" from a bar drawn along the ladder,
    "straddle" with one hook on bar k and the other on bar k+1; normalized per reset
    draw (``start_modes.mid_ladder=1`` with ``bar0=1``: half each)."""
    rewards: dict[str, RewardTermConfig] = field(default_factory=brachiate_rewards)
    """The reward block (module docstring); ``hand_progress`` picks the hand progress terms
    paid (:data:`HAND_TERMS`); ``rewards.<name>.weight=0`` drops a term."""
    terminations: dict[str, TerminationTermConfig] = field(
        default_factory=brachiate_terminations)
    """``fell`` (the drop), ``stagnation`` (``tasks.brachiation.terminations``: no progress
    step for ``params.seconds`` away from the goal ends the episode)."""
    success: SuccessConfig = field(default_factory=lambda: SuccessConfig(goal_reached))
    """The goal reached while hanging, latched (``tasks.brachiation.success``)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.hand_progress not in HAND_PROGRESS:
            raise ValueError(f"BrachiateConfig.hand_progress={self.hand_progress!r}: choose one "
                             f"of {HAND_PROGRESS}")
        check_start_modes(self.start_modes, "BrachiateConfig")
        for f in ("goal_radius", "goal_tracking_scale"):
            if not getattr(self, f) > 0:
                raise ValueError(f"BrachiateConfig.{f}={getattr(self, f)!r}: must be > 0")
        stag = self.terminations.get("stagnation")
        if stag is None or not stag.params.get("seconds", 0.0) > 0:
            raise ValueError("BrachiateConfig.terminations.stagnation: needs params.seconds > 0 "
                             "[s] (the timer and the critic state read it)")


class Brachiate(LadderTask):
    name = "brachiate"
    starts_hanging = True
    config: BrachiateConfig

    def setup_task(self, env) -> None:
        self.progress = ClosestApproach(env.num_envs, 3, self.config.progress_step_m)
        self.stagnated = torch.zeros(env.num_envs, dtype=torch.bool)
        self.reached = torch.zeros(env.num_envs, dtype=torch.bool)
        #: each env's start mode (index into START_MODES) and start bar
        self.start_mode = torch.zeros(env.num_envs, dtype=torch.long)
        self.start_bar = torch.zeros(env.num_envs, dtype=torch.long)
        self.mode_probs = mode_probabilities(self.config.start_modes)
        # Only a config with some weight off bar 0 draws modes: the default stays bit for
        # bit the bar-0 start (same random draws).
        self.draws_modes = bool(self.mode_probs[0] < 1.0)
        if self.draws_modes and self.hang is None:
            raise ValueError(f"BrachiateConfig.start_modes={self.config.start_modes!r}: this "
                             "brachiate block does not start hanging (a traverse's starts "
                             "standing); leave start_modes at bar0 here")
        self.bar_starts = None
        if self.mode_probs[START_MODES.index("mid_ladder")] > 0:
            self.bar_starts = settle_bar_starts(env, self.ladder, self.hang, self.ref,
                                                self.nominal, self.config.nominal)
        self.straddles = None
        if self.mode_probs[START_MODES.index("straddle")] > 0:
            self.straddles = settle_straddle_starts(
                env, self.ladder, self.hang, self.ref, self.nominal, self.config.nominal,
                self.config.grasp_radius, self.cup_local, self.cup_offset)

    # -- episodes -----------------------------------------------------------------
    def reset(self, env, env_ids: torch.Tensor) -> None:
        self.assign_variants(env, env_ids)
        variants = self.ladder.variant[env_ids]
        start = torch.zeros(len(env_ids), dtype=torch.long)
        if self.draws_modes:
            mode = draw_modes(self.mode_probs, len(env_ids), env.gen)
            mid = mode == START_MODES.index("mid_ladder")
            if mid.any():
                start[mid] = draw_start_bars(self.bar_starts.ok[variants[mid]], env.gen)
            qpos = self.hang.qpos[variants]
            if self.bar_starts is not None:
                qpos = torch.where(mid[:, None], self.bar_starts.qpos[variants, start], qpos)
            straddle = mode == START_MODES.index("straddle")
            if straddle.any():
                rows = torch.nonzero(straddle).flatten()
                v = variants[rows]
                bar, side, has = draw_straddles(self.straddles.ok[v], env.gen)
                # A variant without a straddle (bars beyond reach) hangs from bar 0.
                qpos[rows[has]] = self.straddles.qpos[v[has], bar[has], side[has]]
                start[rows[has]] = bar[has]
                mode[rows[~has]] = START_MODES.index("bar0")
            self.start_mode[env_ids] = mode
            self.write_hanging_start(env, env_ids, qpos)
        else:
            self.write_hanging_start(env, env_ids)
        self.start_bar[env_ids] = start
        # A goal bar ahead of the start bar, up to n-2 (the ladders have >= 3 bars here).
        levels = env.curriculum.levels[env_ids] if self.config.goal_curriculum else None
        u = torch.rand(len(env_ids), generator=env.gen, dtype=torch.float64)
        goal_bar = draw_goal_bars(start, self.ladder.num_bars[variants], levels, u)
        self.goal.reset(env_ids, self.ladder.centres[variants, goal_bar, :2], bar=goal_bar)
        self.observe(env)
        self.begin(env, env_ids)

    def begin(self, env, env_ids: torch.Tensor) -> None:
        """Start the progress bookkeeping of ``env_ids`` from the current state."""
        self.progress.reset(env_ids, self.tracked_distance(env)[env_ids])
        self.stagnated[env_ids] = False
        self.reached[env_ids] = False

    def tracked_distance(self, env) -> torch.Tensor:
        """(N, 3): the base's planar goal distance and each hook's distance to a seat on
        the goal bar [m] (module docstring, "hand progress"; planar distance to the goal
        for a goal that is not a bar): left, right; with ``hand_progress="trailing"``
        the trailing (farther) hook, then the leading one (tracked for stagnation only)."""
        base = self.goal.distance_xy(env.base_pos)
        hooks = self.hook_to_goal_bar(env)
        if self.config.hand_progress == "trailing":
            hooks = torch.stack([hooks.max(dim=1).values, hooks.min(dim=1).values], dim=1)
        return torch.cat([base[:, None], hooks], dim=1)

    def hook_to_goal_bar(self, env) -> torch.Tensor:
        """(N, 2) distance of each hook's cup line to the goal bar's axis beyond the cup
        offset (0: seated on it) [m]; planar distance to the goal where ``goal.bar`` is -1."""
        points = self.contacts.hand_point
        bar = self.goal.bar.clamp(min=0)
        rows = torch.arange(env.num_envs)
        axis = self.ladder.of_env("endpoints")[rows, bar][:, None]  # (N, 1, 2, 3)
        dist, _, _ = closest_on_bars(points, axis, torch.ones(env.num_envs, 1, dtype=torch.bool))
        seat = (dist - self.cup_offset).clamp(min=0.0)
        return torch.where((self.goal.bar >= 0)[:, None], seat, self.goal.distance_xy(points))

    def at_goal(self, env) -> torch.Tensor:
        return self.goal.distance_xy(env.base_pos) < self.config.goal_radius

    def on_goal_bar(self, env) -> torch.Tensor:
        """(N,) a hook is at the goal bar (True where the goal is not a bar)."""
        c = self.contacts
        on = (c.hand_at_bar & (c.hand_bar == self.goal.bar[:, None])).any(dim=1)
        return on | (self.goal.bar < 0)

    def at_goal_hanging(self, env) -> torch.Tensor:
        """(N,) the goal reached this step: base within ``goal_radius``, hanging by both
        hooks, one of them on the goal bar (this task's success, the traverse's
        jump-down trigger)."""
        return self.at_goal(env) & self.contacts.hanging & self.on_goal_bar(env)

    def bookkeep(self, env) -> None:
        # Progress pays only while a hook holds a bar: approach gained in free fall is
        # collected only once the robot is hooked again, so flinging the hands at the goal
        # and dropping off pays nothing.
        at_bar = self.contacts.hand_at_bar
        holding = at_bar.all(dim=1) if self.config.progress_both_hooks else at_bar.any(dim=1)
        self.progress.update(self.tracked_distance(env), active=holding)
        self.reached |= self.at_goal_hanging(env)
        self.stagnated = self.stagnant(env, self.stagnation_s)

    @property
    def stagnation_s(self) -> float:
        """[s] the ``stagnation`` termination's ``seconds``."""
        return self.config.terminations["stagnation"].params["seconds"]

    def stagnant(self, env, seconds: float) -> torch.Tensor:
        """(N,) no progress step for ``seconds`` while away from the goal, not yet reached.
        Once reached, the goal cannot be approached further: hanging on near it after that
        is no stagnation (it ended the episode as a failure, erasing the success)."""
        idle_s = self.progress.steps_since.double() * env.dt
        return (idle_s > seconds) & ~self.at_goal(env) & ~self.reached

    def critic_state(self, env) -> torch.Tensor:
        """(N, 2): the stagnation timer as a fraction of ``stagnation_s``, goal reached."""
        idle = self.progress.steps_since.double() * env.dt / self.stagnation_s
        return torch.stack([idle, self.reached.double()], dim=1)

    # -- rewards ----------------------------------------------------------------------
    def reward_configs(self) -> dict[str, RewardTermConfig]:
        """The declared terms, less the hand progress terms ``hand_progress`` does not pay."""
        unpaid = {n for key, names in HAND_TERMS.items() if key != self.config.hand_progress
                  for n in names}
        return {name: term for name, term in self.config.rewards.items() if name not in unpaid}

    # -- terminations -------------------------------------------------------------------
    def foot_down_off_bar(self) -> torch.Tensor:
        """(N,) a foot touches something while no hook is at a bar."""
        c = self.contacts
        return c.foot_contact.any(dim=1) & ~c.hand_at_bar.any(dim=1)

    def dropped(self, env) -> torch.Tensor:
        return self.fell(env) | self.foot_down_off_bar()
