"""Ducking under thin overhead obstacles: walk to a planar goal past bars, touching none.

Paper, "Ducking Under Thin Obstacles": a standalone policy "conditioned to
follow goal positions while avoiding overhanging obstacles", distilled from a
height-map teacher that follows AME-2's position-conditioned formulation (see
:mod:`sparsetrav.tasks.ducking.height_map` for the map). The reward table gives
no ducking terms beyond naming AME-2, so the block below is ours, built from
the paper's own brachiation row for the goal terms.

Episode
    The robot starts standing (keyframe ``stand``) at the world origin facing
    +x, moved back if needed so its base is ``start_margin`` short of the
    nearest obstacle end, turned by U(±``start_yaw``) and perturbed by the
    paper's initial-state randomization (base x/y ±0.5 m, velocities, joint
    offsets) when domain randomization is on, joint offsets redrawn where the
    robot would intersect itself and the soles put on the floor
    (:mod:`sparsetrav.core.env.standing_start`); x is then clamped so the
    perturbation never pushes the start closer than ``start_margin``. The
    planar goal lies ``goal_beyond`` past the farthest obstacle centre (x) at
    lateral ``goal_lateral`` (world y). With no obstacles the goal is that far
    past ``terrain.along_path[0]``.
Command (student) (N, 2)
    The goal relative to the base in its yaw frame [m].
Privileged (N, 3 + 2·nx·ny), teacher and critic only
    Goal in the base yaw frame (2) [m], base height (1) [m, world z], the
    height map flattened (ground channel, then clearance channel); 377 with
    the default map. The env appends its own privileged state after it.
Rewards (task block, :mod:`sparsetrav.tasks.ducking.rewards`; the env adds the shared
base block). d = planar distance
base→goal [m]; "rate" terms are per second (× dt), "event" terms are not.

    ===================  =====================================================  ======  =====
    term                 definition                                             weight  kind
    ===================  =====================================================  ======  =====
    goal_tracking        1 / (1 + d² / σ), σ = 0.3 m² (paper, brachiation row)  10      rate
    progress             +1 per 2 cm of new closest approach of the base        3       event
    heading              |heading error to the goal| [rad], while d > r_goal    −0.5    rate
    stand_still          base planar speed [m/s], while d ≤ r_goal              −1      rate
    overhead_contact     upper-body bodies touching an obstacle (count)         −5      rate
    fall                 episode ends in a fall                                 −200    event
    ===================  =====================================================  ======  =====

    The block also lists gait-shaping terms at weight 0, not paid until a run sets a
    weight (:mod:`sparsetrav.tasks.ducking.gait`).

    "Upper body" is the torso body's kinematic subtree (torso, head, lidar,
    arms, hooks). There is no per-contact geom pair in the batch outputs, so a
    body "touches an obstacle" when its contact force exceeds 1 N and its
    frame is above ``overhead_contact_min_height``: every obstacle is far above
    that (clearance ≥ 1.1 m) and the floor far below; a torso on the floor has
    fallen and ends the episode anyway.
Terminations
    The config's ``terminations`` (:mod:`sparsetrav.tasks.ducking.terminations`):
    ``base_too_low`` (base z below a height), ``torso_tilt`` (torso z axis too far from
    vertical); either is a fall. Time-outs are the env's.
Success (drives the curriculum)
    The config's ``success`` (:mod:`sparsetrav.tasks.ducking.success`): the base came
    within ``goal_radius`` of the goal during the episode and no upper-body obstacle
    contact happened.
Curriculum
    The ``K = terrain_variants`` pool variants are spread over
    ``curriculum_levels`` distinct levels in [0, 1] (about K / levels variants
    each, so an env at a level still sees several terrains; one level means
    all at level 1). At level ℓ an obstacle's clearance is drawn
    from the top part ``(hi − f·(hi − lo), hi)`` of ``terrain.clearance``,
    f = floor + (1 − floor)·ℓ (lower is harder; level 0 with floor 0 puts every
    bar at 1.5 m, above the standing robot's 1.39 m), and the obstacle count
    from ``(lo, lo + round(ℓ·(hi − lo)))`` of ``terrain.count``. Level 1 opens
    both full ranges. The goal distance grows with the env's own level too: the
    goal sits at the fraction g = ``goal_floor`` + (1 − ``goal_floor``)·ℓ of the
    way from the start to the goal described above (g = 1 from level 1). Our
    addition, not AME-2's: with the full distance (2–5 m) at level 0 no
    success is possible before the teacher walks, so the curriculum could not
    move; at level 0 the goal is about one step away.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
import torch

from sparsetrav.core.env.balance_assist import BalanceAssistConfig
from sparsetrav.core.env.base_rewards import CONTACT_THRESHOLD_N
from sparsetrav.core.env.gait_rewards import AirTimeState
from sparsetrav.core.env.proprio import to_yaw_frame
from sparsetrav.core.env.randomization import perturb_initial_state
from sparsetrav.core.env.reward_terms import RewardTermConfig
from sparsetrav.core.env.standing_start import StandingStartProbe, settle_standing_start
from sparsetrav.core.env.success import SuccessConfig
from sparsetrav.core.env.task import Task, TaskConfig
from sparsetrav.core.env.terminations import TerminationTermConfig
from sparsetrav.core.env.terrain_pool import TerrainPool
from sparsetrav.core.sim.mirror import ColumnMirror
from sparsetrav.tasks.ducking.height_map import HeightMap, HeightMapConfig, base_yaw
from sparsetrav.tasks.ducking.rewards import ducking_rewards
from sparsetrav.tasks.ducking.success import reached_untouched
from sparsetrav.tasks.ducking.terminations import (
    TERMINATION_ALIASES,
    ducking_terminations,
)
from sparsetrav.tasks.ducking.terrain.levelled import LevelledOverheadBars, pool_levels
from sparsetrav.tasks.ducking.terrain.overhead_bars import OverheadBarsConfig

PROGRESS_STEP_M = 0.02  # one progress point per 2 cm of closest approach (paper)
GOAL_MIRROR = ColumnMirror(negate=(1,))  # a goal (x, y) in the base yaw frame: y -> -y


@dataclass(frozen=True)
class DuckingConfig(TaskConfig):
    """The ducking task; lengths in m, angles in rad."""

    #: the key of the old weight table: ``rewards.goal_sigma`` is goal_tracking's σ
    #: (``rewards.<term>=W`` still sets a weight: the term configs' shorthand)
    #: ``min_base_height`` and ``max_tilt`` are the terminations' params
    override_aliases: ClassVar[dict[str, tuple[str, ...]]] = {
        "rewards.goal_sigma": ("rewards.goal_tracking.params.sigma",), **TERMINATION_ALIASES}

    episode_length_s: float = 12.0  # goals lie up to ~5.5 m ahead
    balance_assist: BalanceAssistConfig = field(
        default_factory=lambda: BalanceAssistConfig(enabled=True))
    """Fading upright wrench at low curriculum levels (``core.env.balance_assist``)."""
    terrain: OverheadBarsConfig = field(default_factory=OverheadBarsConfig)
    height_map: HeightMapConfig = field(default_factory=HeightMapConfig)
    rewards: dict[str, RewardTermConfig] = field(default_factory=lambda: ducking_rewards())
    """The reward block (module docstring); ``rewards.<name>.weight=0`` drops a term."""
    terminations: dict[str, TerminationTermConfig] = field(
        default_factory=lambda: ducking_terminations())
    """Falls (``sparsetrav.tasks.ducking.terminations``); ``terminations.<name>=false``
    drops one."""
    success: SuccessConfig = field(default_factory=lambda: SuccessConfig(reached_untouched))
    """Goal reached, no overhead contact (``sparsetrav.tasks.ducking.success``)."""
    curriculum_levels: int = 8  # distinct levels the K pool variants are spread over (<= K)
    curriculum_floor: float = 0.0  # fraction of the clearance range open at level 0
    goal_beyond: tuple[float, float] = (0.8, 1.5)  # goal x past the farthest obstacle centre
    goal_lateral: tuple[float, float] = (-0.5, 0.5)  # goal world y
    goal_radius: float = 0.3  # planar base distance that counts as reached
    goal_floor: float = 0.15  # fraction of the start-to-goal way the goal sits at level 0
    start_margin: float = 0.5  # base x at least this far before the nearest obstacle end
    start_yaw: float = 0.3  # start heading drawn from U(±start_yaw)
    overhead_contact_min_height: float = 0.6  # body frame z above which a contact is overhead

    def __post_init__(self) -> None:
        for name in ("goal_beyond", "goal_lateral"):
            low, high = getattr(self, name)
            if low > high:
                raise ValueError(f"DuckingConfig.{name}={getattr(self, name)!r}: low > high")
        if self.curriculum_levels < 1:
            raise ValueError(f"DuckingConfig.curriculum_levels={self.curriculum_levels!r}: "
                             "need at least one level")
        if not 0.0 < self.goal_floor <= 1.0:
            raise ValueError(f"DuckingConfig.goal_floor={self.goal_floor!r}: a fraction in "
                             "(0, 1] (1 = the full goal distance at every level)")
        if not 0.0 <= self.curriculum_floor <= 1.0:
            raise ValueError(f"DuckingConfig.curriculum_floor={self.curriculum_floor!r}: a "
                             "fraction in [0, 1]")
        if self.terrain.clearance[0] <= self.height_map.split_height:
            raise ValueError(
                f"DuckingConfig.terrain.clearance={self.terrain.clearance!r} reaches down to "
                f"height_map.split_height={self.height_map.split_height!r}: the map would read "
                "bars as ground; lower split_height or raise the clearance")
        for name in ("goal_radius", "start_margin", "start_yaw"):
            if getattr(self, name) < 0:
                raise ValueError(f"DuckingConfig.{name}={getattr(self, name)!r}: must be >= 0")


# -- small geometry helpers ---------------------------------------------------------------


def wrap_angle(angle: torch.Tensor) -> torch.Tensor:
    """Angles [rad] wrapped to [−π, π)."""
    return torch.remainder(angle + math.pi, 2.0 * math.pi) - math.pi


def yaw_quat_mul(yaw: torch.Tensor, quat: torch.Tensor) -> torch.Tensor:
    """(N, 4) rotation about world z by (N,) yaw [rad], applied after (N, 4) ``quat``."""
    half = 0.5 * yaw
    w1, z1 = torch.cos(half), torch.sin(half)
    w2, x2, y2, z2 = quat.unbind(dim=1)
    return torch.stack([w1 * w2 - z1 * z2, w1 * x2 - z1 * y2, w1 * y2 + z1 * x2,
                        w1 * z2 + z1 * w2], dim=1)


# -- the task -----------------------------------------------------------------------------


class DuckingTask(Task):
    """Goal-conditioned walking under thin overhead bars (see the module docstring).

    Per-env state (N leading): ``goal`` (N, 2) world xy [m], ``closest`` (N,) best planar
    distance so far [m], ``progress_steps`` (N,) progress points of the last step,
    ``touched`` / ``reached`` (N,) bool over the episode, ``fell`` (N,) bool of the last step.
    """

    name = "ducking"

    def __init__(self, config: DuckingConfig | None = None) -> None:
        super().__init__(config or DuckingConfig())
        self.height_map = HeightMap(self.config.height_map)

    # -- construction ----------------------------------------------------------------------
    def build_scene(self, env):
        cfg = self.config
        terrain = LevelledOverheadBars(cfg.terrain, cfg.curriculum_floor)
        self.pool = TerrainPool(terrain, cfg.terrain_variants, env.np_rng,
                                levels=pool_levels(cfg.terrain_variants, cfg.curriculum_levels))
        spec = env.robot.build_scene("standing")
        self.pool.add_to(spec)
        return spec

    def setup(self, env) -> None:
        self.pool.bind(env.backend, env.model.geom_pos, env.model.geom_quat)
        # Per-variant placement numbers (K,): where the first obstacle begins in x (start
        # before it) and where the farthest obstacle centre lies (goal past it).
        first, last = [], []
        for info in self.pool.infos:
            ends = info.endpoints
            first.append(ends[..., 0].min() if len(ends) else math.inf)
            last.append(ends.mean(axis=1)[:, 0].max() if len(ends)
                        else self.config.terrain.along_path[0])
        self.first_x = torch.tensor(first, dtype=torch.float64)
        self.last_x = torch.tensor(last, dtype=torch.float64)
        layout = env.backend.layout
        self.stand_key = env.robot.scene_keyframes["standing"]
        self.start_probe = StandingStartProbe(env.backend.model_of_env(0), env.ids.base)
        torso = env.ids.torso
        parent = env.model.body_parentid
        upper = [b for b in range(layout.nbody) if self._descends(b, torso, parent)]
        self.upper_bodies = torch.tensor(upper)
        n = env.num_envs
        self.goal = torch.zeros(n, 2, dtype=torch.float64)
        self.closest = torch.zeros(n, dtype=torch.float64)
        self.progress_steps = torch.zeros(n, dtype=torch.float64)
        self.touched = torch.zeros(n, dtype=torch.bool)
        self.reached = torch.zeros(n, dtype=torch.bool)
        self.fell = torch.zeros(n, dtype=torch.bool)
        self.air_time_state = AirTimeState()  # feet_air_time's per-foot air time

    @staticmethod
    def _descends(body: int, ancestor: int, parent: np.ndarray) -> bool:
        while body != 0:
            if body == ancestor:
                return True
            body = int(parent[body])
        return ancestor == 0

    # -- episodes ----------------------------------------------------------------------------
    def reset(self, env, env_ids: torch.Tensor) -> None:
        cfg, gen, n = self.config, env.gen, len(env_ids)
        variants = self.pool.variants_for_levels(env.curriculum.levels[env_ids], gen)
        self.pool.assign(env.backend, env_ids, variants)

        env.backend.reset(env_ids, keyframe=self.stand_key)
        qpos, qvel = env.backend.qpos[env_ids].clone(), env.backend.qvel[env_ids].clone()
        limit_x = self.first_x[variants] - cfg.start_margin
        qpos[:, 0] += torch.clamp(limit_x, max=0.0)
        yaw = cfg.start_yaw * (2.0 * torch.rand(n, generator=gen, dtype=torch.float64) - 1.0)
        qpos[:, 3:7] = yaw_quat_mul(yaw, qpos[:, 3:7])
        if env.env_cfg.randomization.enabled:
            nominal = qpos[:, 7:].clone()
            perturb_initial_state(qpos, qvel, env.env_cfg.randomization.initial_state, gen)
            settle_standing_start(qpos, nominal, env.env_cfg.randomization.initial_state, gen,
                                  self.start_probe)
        qpos[:, 0] = torch.minimum(qpos[:, 0], limit_x)
        env.backend.set_state(env_ids, qpos, qvel)

        u = torch.rand(n, 2, generator=gen, dtype=torch.float64)
        (bx0, bx1), (gy0, gy1) = cfg.goal_beyond, cfg.goal_lateral
        full = torch.stack([self.last_x[variants] + bx0 + (bx1 - bx0) * u[:, 0],
                            gy0 + (gy1 - gy0) * u[:, 1]], dim=1)
        way = cfg.goal_floor + (1.0 - cfg.goal_floor) * env.curriculum.levels[env_ids]
        self.goal[env_ids] = qpos[:, :2] + way[:, None] * (full - qpos[:, :2])
        self.closest[env_ids] = torch.linalg.norm(self.goal[env_ids] - qpos[:, :2], dim=1)
        self.progress_steps[env_ids] = 0.0
        self.touched[env_ids] = False
        self.reached[env_ids] = False
        self.fell[env_ids] = False

    def post_physics(self, env) -> None:
        d = self.goal_distance(env)
        # Whole 2 cm steps of new closest approach; the remainder carries over.
        steps = torch.floor((self.closest - d).clamp(min=0.0) / PROGRESS_STEP_M)
        self.closest -= steps * PROGRESS_STEP_M
        self.progress_steps = steps
        self.touched |= self.overhead_contacts(env).any(dim=1)
        self.reached |= d <= self.config.goal_radius

    # -- quantities the terms share ------------------------------------------------------------
    def goal_distance(self, env) -> torch.Tensor:
        """(N,) planar base-to-goal distance [m]."""
        return torch.linalg.norm(self.goal - env.base_pos[:, :2], dim=1)

    def goal_in_base(self, env) -> torch.Tensor:
        """(N, 2) goal relative to the base, base yaw frame [m]."""
        return to_yaw_frame(self.goal - env.base_pos[:, :2], base_yaw(env.base_quat))

    def heading_error(self, env) -> torch.Tensor:
        """(N,) bearing of the goal minus the base heading, wrapped [rad]."""
        rel = self.goal - env.base_pos[:, :2]
        return wrap_angle(torch.atan2(rel[:, 1], rel[:, 0]) - base_yaw(env.base_quat))

    def upper_contact_force(self, env) -> torch.Tensor:
        """(N, U) |contact force| on each upper-body body [N] (disturbance wrench removed)."""
        return env.body_contact_force[:, self.upper_bodies]

    def overhead_contacts(self, env) -> torch.Tensor:
        """(N, U) bool: upper-body body touches an obstacle (force > 1 N, frame above the
        overhead height gate)."""
        high = env.backend.xpos[:, self.upper_bodies, 2] > self.config.overhead_contact_min_height
        return (self.upper_contact_force(env) > CONTACT_THRESHOLD_N) & high

    # -- outputs -------------------------------------------------------------------------------
    def command(self, env) -> torch.Tensor:
        return self.goal_in_base(env)

    def privileged(self, env) -> torch.Tensor:
        hmap = self.height_map.flat(env.backend, env.base_pos, base_yaw(env.base_quat))
        return torch.cat([self.goal_in_base(env), env.base_pos[:, 2:3], hmap], dim=1)

    def critic_state(self, env) -> torch.Tensor:
        """(N, 2): goal reached, an obstacle touched (this episode)."""
        return torch.stack([self.reached.double(), self.touched.double()], dim=1)

    def mirror_observation(self, env, group: str, x: torch.Tensor) -> torch.Tensor:
        """Mirrors (y -> -y): ``command`` and the goal in ``privileged`` get y negated, the
        height map its columns flipped (:meth:`HeightMap.mirror_flat`), base height and
        ``critic_state`` (flags) are unchanged."""
        if group == "command":
            return GOAL_MIRROR(x)
        if group == "privileged":
            return torch.cat([GOAL_MIRROR(x[:, :3]), self.height_map.mirror_flat(x[:, 3:])], dim=1)
        if group == "critic_state":
            return x
        return super().mirror_observation(env, group, x)

    def failures(self, env) -> dict[str, torch.Tensor]:
        masks = super().failures(env)
        # A fall (the "fall" term) is whichever declared termination ends the episode.
        self.fell = torch.zeros(env.num_envs, dtype=torch.bool)
        for mask in masks.values():
            self.fell = self.fell | mask
        return masks
