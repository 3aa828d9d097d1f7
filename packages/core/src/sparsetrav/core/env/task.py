"""What a task module implements. The env runtime (:class:`SparsetravEnv`) owns the loop.

A task is one readable file (dm_control style): it builds its scene, samples
start states and commands, declares its observation groups, reward terms,
terminations and success rule as data in its config, and (for
multi-phase tasks) which phase each env is in. Everything is batched torch on
``(num_envs, ...)`` through the env's backend; no task calls mujoco.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass, field
from typing import ClassVar

import torch

from sparsetrav.core.env.balance_assist import BalanceAssistConfig
from sparsetrav.core.env.curriculum import CurriculumConfig
from sparsetrav.core.env.observations import ObservationGroupConfig, default_observations
from sparsetrav.core.env.reward_terms import RewardTermConfig, build_terms, success_reward
from sparsetrav.core.env.rewards import RewardTerm
from sparsetrav.core.env.success import SuccessConfig, evaluate_success
from sparsetrav.core.env.terminations import evaluate_terminations


@dataclass(frozen=True)
class TaskConfig:
    """Settings every task has; tasks subclass this with their own fields."""

    #: ``success_bonus=W`` (saved runs) is the success term's weight
    override_aliases: ClassVar[dict[str, tuple[str, ...]]] = {
        "success_bonus": ("rewards.success.weight",)}

    robot: str = "pm01"  # registered robot
    episode_length_s: float = 10.0  # time-out [s]
    action_scale: float = 0.25  # joint target = default + scale * action [rad]
    # Per-joint exceptions to action_scale, "JOINT_NAME=SCALE" entries (env.action_scale).
    joint_action_scale: tuple[str, ...] = ()
    history_length: int = 4  # proprio frames in the student observation
    terrain_variants: int = 32  # per-env terrain pool size
    lidar: bool = True  # attach a lidar to the observations (group "lidar")
    lidar_sensor: str = "e1r"  # registered sensor: e1r (training noise), e1r-validation, ...
    lidar_overrides: tuple[str, ...] = ()  # --set style overrides of the sensor's config
    # The observation groups, name -> ObservationGroupConfig (core.env.observations), in
    # the order the env's TensorDict holds them.
    observations: dict[str, ObservationGroupConfig] = field(
        default_factory=default_observations)
    # Fading upright couple on the base for standing tasks (off unless the task turns it on).
    balance_assist: BalanceAssistConfig = field(default_factory=BalanceAssistConfig)
    # The reward terms, name -> RewardTermConfig (core.env.reward_terms), in the order
    # logged; a task's own block ends with "success" (success_reward: paid once, on the
    # step an episode ends as a success; weight 0 = no term).
    rewards: dict[str, RewardTermConfig] = field(
        default_factory=lambda: {"success": success_reward()})
    # How each env's curriculum level moves with its episodes' outcomes (core.env.curriculum:
    # rule, steps, window); what a level sets is the task's own (its terrain's curriculum
    # fields). env.curriculum.* refines it for one run (make_env starts from this one).
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)
    # When an episode counts as a success (core.env.success): func(env, **params) -> (N,) bool.
    success: SuccessConfig = field(default_factory=SuccessConfig)
    # End the episode on the step it first counts as a success: a termination (no
    # bootstrap), counted as a success by the curriculum and the scorers.
    end_on_success: bool = False


class Task(abc.ABC):
    """Base class of a task; subclasses override the abstract hooks."""

    config: TaskConfig
    name: str = "task"
    #: names of the phases this task reports (index = phase id)
    phases: tuple[str, ...] = ("main",)

    def __init__(self, config: TaskConfig) -> None:
        self.config = config

    # -- construction ------------------------------------------------------------
    @abc.abstractmethod
    def build_scene(self, env) -> object:
        """Return the uncompiled scene spec (robot + world), e.g. robot.build_scene(...) plus a
        :class:`TerrainPool` added with ``pool.add_to(spec)``; keep the pool on ``self``."""

    def setup(self, env) -> None:
        """After the backend exists: resolve ids, bind pools, allocate buffers.

        A task whose natural pose is not the robot's default (hanging: arms
        overhead) writes it to ``env.action_offset`` (J,) here: zero action then
        means that pose.
        """

    # -- episodes -----------------------------------------------------------------
    @abc.abstractmethod
    def reset(self, env, env_ids: torch.Tensor) -> None:
        """Write start states (via ``env.backend.set_state``), commands and terrain variants."""

    def pre_physics(self, env) -> None:
        """Before the control step's physics (e.g. release triggers)."""

    def post_physics(self, env) -> None:
        """After physics, before observations/rewards (e.g. progress bookkeeping)."""

    # -- outputs (read by the default observation terms, core.env.observations; ``env``
    # there is the step's TermEnv) -------------------------------------------------
    @abc.abstractmethod
    def command(self, env) -> torch.Tensor:
        """(N, C) command the student sees (planar goal, trigger, ...)."""

    @abc.abstractmethod
    def privileged(self, env) -> torch.Tensor:
        """(N, P) task-specific privileged state for teachers and critics."""

    def critic_state(self, env) -> torch.Tensor | None:
        """(N, C) episode state only the critic sees with ``env.critic_state`` (timers,
        flags that decide what the episode still pays), or None."""
        return None

    def aux_targets(self, env) -> torch.Tensor | None:
        """(N, A) targets of auxiliary heads (the centerline decoder), or None."""
        return None

    def observation_groups(self) -> dict[str, ObservationGroupConfig]:
        """The groups this task emits, as declared in its config's ``observations``
        (:mod:`~sparsetrav.core.env.observations`)."""
        groups = getattr(self.config, "observations", None)
        return default_observations() if groups is None else dict(groups)

    def reward_configs(self) -> dict[str, RewardTermConfig]:
        """The terms this task pays, as declared in its config's ``rewards``
        (``name -> RewardTermConfig``, :mod:`~sparsetrav.core.env.reward_terms`); a task
        whose settings select among its declared terms filters them here."""
        return dict(getattr(self.config, "rewards", {}))

    def reward_terms(self) -> list[RewardTerm]:
        """The manager's terms of :meth:`reward_configs` (the env adds the shared base
        block)."""
        return build_terms(self.reward_configs())

    def failures(self, env) -> dict[str, torch.Tensor]:
        """Named (N,) bool failure terminations: the enabled, non-time-out entries of the
        config's ``terminations`` (``name -> TerminationTermConfig``,
        :mod:`~sparsetrav.core.env.terminations`), read through ``env.term_env(self)``."""
        return evaluate_terminations(getattr(self.config, "terminations", {}),
                                     env.term_env(self))

    def time_outs(self, env) -> dict[str, torch.Tensor]:
        """Named (N,) bool terminations that cut the episode (``time_out`` entries of the
        config's ``terminations``; the env's own ``time_out`` comes after them)."""
        terms = getattr(self.config, "terminations", {})
        if not any(t.time_out and t.enabled for t in terms.values()):
            return {}  # most tasks: no view to build
        return evaluate_terminations(terms, env.term_env(self), time_out=True)

    def success(self, env) -> torch.Tensor:
        """(N,) bool: the episode counts as a success (drives the curriculum; with
        ``end_on_success`` it ends the episode the first step it is true): the config's
        ``success`` rule read through ``env.term_env(self)``."""
        return evaluate_success(self.config.success, env.term_env(self))

    def mirror_observation(self, env, group: str, x: torch.Tensor) -> torch.Tensor:
        """The left/right mirror (y -> -y) of this task's part of observation ``group``.

        ``x`` is (n, D): the columns of one term of ``group`` whose config names no
        ``mirror`` (:mod:`~sparsetrav.core.env.observations`; by default all of
        ``command`` and ``aux``, the head of ``privileged`` that :meth:`privileged`
        returns, the tail of ``critic_state`` that :meth:`critic_state` returns); rows are
        any batch of observations, not necessarily the env's. The result has the shape of
        ``x``: the observation the mirrored state would give
        (``sparsetrav.core.env.mirror``). Symmetry augmentation needs it for every such
        term the env emits; by default there is none.
        """
        raise NotImplementedError(
            f"task {self.name!r} has no mirror for observation group {group!r}: symmetry "
            "augmentation (symmetry.enabled) needs Task.mirror_observation for it")

    def phase(self, env) -> torch.Tensor:
        """(N,) long phase id (index into :attr:`phases`)."""
        return torch.zeros(env.num_envs, dtype=torch.long)
