"""What every ladder task shares: config fields, the ladder scene, the nominal pose, contacts.

A ladder task (jump-up, brachiate, jump-down, traverse) subclasses
:class:`LadderTask`, which builds the scene (robot's standing scene + the ladder
pool), resolves the nominal hang pose (:mod:`~sparsetrav.tasks.brachiation.hang_start`)
and offsets every action by it, computes the per-step contact state every
reward block reads (:class:`ContactState`), and emits the shared command and
privileged bar observation.
"""

from __future__ import annotations

import types
from dataclasses import dataclass, field
from typing import ClassVar

import torch

from sparsetrav.core.env import Task, TaskConfig
from sparsetrav.core.env.proprio import quat_rotate_inverse
from sparsetrav.core.env.randomization import perturb_initial_state
from sparsetrav.core.env.reward_terms import RewardTermConfig
from sparsetrav.core.env.term_env import TermEnv
from sparsetrav.core.sim.mirror import AXIAL, POLAR, ColumnMirror
from sparsetrav.tasks.brachiation.commands import GoalCommand
from sparsetrav.tasks.brachiation.geometry import (
    CONTACT_THRESHOLD_N,
    ContactSensors,
    closest_on_bars,
    points_in_body,
)
from sparsetrav.tasks.brachiation.hang_start import (
    HangReference,
    HangStarts,
    NominalPoseConfig,
    hang_reference,
    nominal_pose,
    settle_hang_starts,
)
from sparsetrav.tasks.brachiation.ladder_scene import LadderScene, mirror_bar_observation
from sparsetrav.tasks.brachiation.terrain.ladder import LadderConfig

#: ``command`` (goal x, y in the base yaw frame, trigger): goal y negated
COMMAND_MIRROR = ColumnMirror(negate=(1,), width=3)
#: ``aux``: bar midpoint (polar), bar axis from its -y end to its +y end (axial)
AUX_MIRROR = ColumnMirror.join(ColumnMirror.vectors(POLAR), ColumnMirror.vectors(AXIAL))


def progress_event(env: TermEnv, column: int) -> torch.Tensor:
    """(N,) closest-approach progress events of ``env.task.progress`` column ``column``."""
    return env.task.progress.events[:, column]


def progress_term(column: int, weight: float) -> RewardTermConfig:
    """A closest-approach progress term: per event, forfeited by an episode that fails
    (see :class:`~sparsetrav.core.env.rewards.RewardManager`)."""
    return RewardTermConfig(progress_event, weight, dt_scaled=False, forfeit_on_failure=True,
                            params={"column": column})


def fell_event(env: TermEnv) -> torch.Tensor:
    """(N,) 1.0 on the step the robot falls (``env.task.fell``; a per-event term)."""
    return env.task.fell(env).double()

@dataclass(frozen=True)
class LadderTaskConfig(TaskConfig):
    """Fields of every ladder task (lengths in m, times in s)."""

    #: ``fall_height=V`` (saved runs) is the ``fell`` termination's height
    override_aliases: ClassVar[dict[str, tuple[str, ...]]] = {
        "fall_height": ("terminations.fell.params.height",)}

    # The student sees the 35 upper rows of the decimated grid (36 x 35, paper).
    lidar_overrides: tuple[str, ...] = ("scan.keep_top_elevations=35",)
    ladder: LadderConfig = field(default_factory=LadderConfig)
    nominal: NominalPoseConfig = field(default_factory=NominalPoseConfig)
    # The forearm rolls turn the hooks off a bar (paper: release by wrist yaw, a 90° turn):
    # 1 rad per unit of action puts a release within reach of exploration
    # (``core.env.action_scale``); the other joints keep ``action_scale``.
    joint_action_scale: tuple[str, ...] = ("J17_ELBOW_YAW_L=1.0", "J22_ELBOW_YAW_R=1.0")
    terrain_levels: int = 4
    """Distinct curriculum levels among the ``terrain_variants`` (``ladder_scene``)."""
    grasp_radius: float = 0.05
    """A hook "is at a bar" when its seat lies this close to a bar axis [m] (the cup
    opening admits a 6 cm circle)."""
    progress_step_m: float = 0.02
    """Closest-approach step that earns +1 in progress terms (paper: 2 cm) [m]."""

    def __post_init__(self) -> None:
        name = type(self).__name__
        for f in ("episode_length_s", "action_scale", "grasp_radius", "progress_step_m"):
            if not getattr(self, f) > 0:
                raise ValueError(f"{name}.{f}={getattr(self, f)!r}: must be > 0")
        fell = getattr(self, "terminations", {}).get("fell")
        if fell is None or not fell.params.get("height", 0.0) > 0:
            raise ValueError(f"{name}.terminations.fell: a ladder task needs a 'fell' "
                             "termination with params.height > 0 [m] (the fall penalty reads it)")
        for f in ("terrain_variants", "terrain_levels"):
            if getattr(self, f) < 1:
                raise ValueError(f"{name}.{f}={getattr(self, f)}: need >= 1")
        if not isinstance(self.ladder, LadderConfig):
            raise ValueError(f"{name}.ladder: expected a LadderConfig, got "
                             f"{type(self.ladder).__name__}")


class ContactState(types.SimpleNamespace):
    """Per-step contact quantities (N envs; hands and feet ordered left, right).

    hand_point (N, 2, 3): points on each hook's centre line at seat depth [m];
    hand_bar_dist (N, 2): their distance to the nearest bar axis beyond the cup
    offset (0 = a bar seated in either cup) [m]; hand_bar (N, 2) long: that bar;
    hand_force / foot_force (N, 2, 3) net contact forces [N]; hand_contact /
    foot_contact (N, 2) bool: force > 1 N; hand_at_bar (N, 2): contact within
    the grasp radius; hand_load (N, 2): downward force on the bar [N] (>= 0,
    0 unless at a bar); hanging (N,): both hooks at a bar and loaded, feet free.
    """


@dataclass
class LadderShared:
    """What the ladder tasks of one env read in common, filled by :meth:`LadderTask.setup`
    (a traverse's phase blocks hold their traverse's: one ladder, goal and contact state).

    ladder: the ladder pool of the scene; sensors: hand and foot contact sensors; ref: the
    reference hang; cup_local (2, 3): a point on each hook's centre line at seat depth, in
    the hook's frame [m]; cup_offset: a seated bar's distance from that line [m]; nominal
    (J,): joint targets at zero action [rad]; stand_qpos (nq,): the standing keyframe;
    goal: the goal command; contacts: this step's :class:`ContactState`; hang: the settled
    hanging starts (None unless the task starts hanging).
    """

    ladder: LadderScene
    sensors: ContactSensors | None = None
    ref: HangReference | None = None
    cup_local: torch.Tensor | None = None
    cup_offset: float = 0.0
    nominal: torch.Tensor | None = None
    stand_qpos: torch.Tensor | None = None
    goal: GoalCommand | None = None
    contacts: ContactState = field(default_factory=ContactState)
    hang: HangStarts | None = None


def _shared(name: str) -> property:
    return property(lambda self: getattr(self.shared, name),
                    doc=f"``shared.{name}`` (:class:`LadderShared`).")


class LadderTask(Task):
    """Shared construction and bookkeeping of the ladder tasks; see the module docstring.

    The state every ladder task reads (ladder, sensors, ref, cup_local, cup_offset,
    nominal, stand_qpos, goal, contacts, hang) lives in :attr:`shared`, a
    :class:`LadderShared`; the attributes of those names read it.
    """

    config: LadderTaskConfig
    shared: LadderShared
    #: whether reset starts hanging (then per-variant hanging starts are settled at setup)
    starts_hanging: bool = False

    ladder = _shared("ladder")
    sensors = _shared("sensors")
    ref = _shared("ref")
    cup_local = _shared("cup_local")
    cup_offset = _shared("cup_offset")
    nominal = _shared("nominal")
    stand_qpos = _shared("stand_qpos")
    goal = _shared("goal")
    contacts = _shared("contacts")
    hang = _shared("hang")

    # -- construction -------------------------------------------------------------
    def build_scene(self, env):
        self.shared = LadderShared(LadderScene(self.config.ladder, self.config.terrain_variants,
                                               env.np_rng, self.config.terrain_levels))
        return self.ladder.build_scene(env)

    def setup(self, env) -> None:
        s = self.shared
        s.ladder.bind(env)
        s.sensors = ContactSensors(env)
        s.ref = hang_reference(env)
        # The hook's centre line at seat depth: a bar seated in the front or the back cup
        # lies ``cup_offset`` from it, so distances beyond that offset are placement errors.
        s.cup_local = s.ref.seat_local.clone()
        s.cup_local[:, 0] = 0.0
        s.cup_offset = float(s.ref.seat_local[:, 0].abs().mean())
        s.nominal = nominal_pose(env, s.ref, self.config.nominal)
        env.action_offset[:] = s.nominal  # zero action = the nominal hang pose
        env.backend.reset([0], keyframe=env.robot.scene_keyframes["standing"])
        s.stand_qpos = env.backend.qpos[0].clone()
        s.goal = GoalCommand(env.num_envs)
        if self.starts_hanging:
            s.hang = settle_hang_starts(env, s.ladder, self.start_bars(env), s.ref, s.nominal,
                                        self.config.nominal)
            if not s.hang.ok.any():
                raise RuntimeError("no ladder variant gave a hanging start; check "
                                   "NominalPoseConfig (the legs may touch the floor)")
        site = env.robot.lidar_site
        self._lidar_site = env.backend.layout.site(site) if site else 0
        self.setup_task(env)
        self.observe(env)

    def setup_task(self, env) -> None:
        """Task-specific buffers (after the ladder, nominal pose and hanging starts exist)."""

    def start_bars(self, env) -> torch.Tensor:
        """(K,) long: the bar each variant's hanging start hangs from (default: the first)."""
        return torch.zeros(self.ladder.num_variants, dtype=torch.long)

    # -- episodes -------------------------------------------------------------------
    def assign_variants(self, env, env_ids: torch.Tensor) -> None:
        """Variants near each env's level; hanging tasks skip variants whose hang failed."""
        variants = self.ladder.pool.variants_for_levels(env.curriculum.levels[env_ids], env.gen)
        if self.hang is not None and not self.hang.ok.all():
            good = torch.nonzero(self.hang.ok).flatten()
            bad = ~self.hang.ok[variants]
            nearest = torch.argmin((self.ladder.levels[variants[bad]][:, None]
                                    - self.ladder.levels[good][None]).abs(), dim=1)
            variants[bad] = good[nearest]
        self.ladder.assign(env, env_ids, variants)

    def post_physics(self, env) -> None:
        self.goal.update(env)
        self.observe(env)
        self.bookkeep(env)

    def bookkeep(self, env) -> None:
        """Task-specific per-step state (progress, timers), after :meth:`observe`."""

    def observe(self, env) -> ContactState:
        """Recompute :attr:`contacts` from the current state."""
        c = self.contacts
        c.hand_point = points_in_body(env, env.ids.hand_bodies, self.cup_local)
        dist, _, c.hand_bar = closest_on_bars(
            c.hand_point, self.ladder.of_env("endpoints"), self.ladder.of_env("valid"))
        c.hand_bar_dist = (dist - self.cup_offset).clamp(min=0.0)
        c.hand_force, c.foot_force = self.sensors.hands(env), self.sensors.feet(env)
        c.hand_contact = torch.linalg.norm(c.hand_force, dim=-1) > CONTACT_THRESHOLD_N
        c.foot_contact = torch.linalg.norm(c.foot_force, dim=-1) > CONTACT_THRESHOLD_N
        c.hand_at_bar = c.hand_contact & (c.hand_bar_dist < self.config.grasp_radius)
        c.hand_load = (-c.hand_force[..., 2]).clamp(min=0.0) * c.hand_at_bar
        loaded = c.hand_at_bar & (c.hand_force[..., 2] < -CONTACT_THRESHOLD_N)
        c.hanging = loaded.all(dim=1) & ~c.foot_contact.any(dim=1)
        return c

    # -- outputs ----------------------------------------------------------------------
    def command(self, env) -> torch.Tensor:
        return self.goal.observation(env)

    def privileged(self, env) -> torch.Tensor:
        return self.ladder.bar_observation(env)

    def aux_targets(self, env) -> torch.Tensor:
        """(N, 6) target of the student's centerline head (paper, "Auxiliary Guidance
        Losses"): the bar whose midpoint is closest to the lidar, as its midpoint
        relative to the base (3, m) and its unit axis (3; sign-free), both in the
        base frame."""
        centres, valid = self.ladder.of_env("centres"), self.ladder.of_env("valid")
        sensor = env.backend.site_xpos[:, self._lidar_site]
        dist = torch.linalg.norm(centres - sensor[:, None, :], dim=-1).masked_fill(~valid, 1e9)
        k = torch.argmin(dist, dim=1)
        rows = torch.arange(env.num_envs)
        ends = self.ladder.of_env("endpoints")[rows, k]  # (N, 2, 3)
        axis = torch.nn.functional.normalize(ends[:, 1] - ends[:, 0], dim=1)
        mid = quat_rotate_inverse(env.base_quat, centres[rows, k] - env.base_pos)
        return torch.cat([mid, quat_rotate_inverse(env.base_quat, axis)], dim=1)

    def mirror_observation(self, env, group: str, x: torch.Tensor) -> torch.Tensor:
        """Mirrors (y -> -y) of the ladder tasks' groups: ``command`` (goal y negated,
        trigger kept), ``privileged`` (bars: :func:`mirror_bar_observation`), ``aux``
        (midpoint polar; the axis runs from a bar's -y end to its +y end, so it maps
        like an axial vector) and ``critic_state`` (timers and flags: unchanged)."""
        if group == "command":
            return COMMAND_MIRROR(x)
        if group == "privileged":
            return mirror_bar_observation(x)
        if group == "aux":
            return AUX_MIRROR(x)
        if group == "critic_state":
            return x
        return super().mirror_observation(env, group, x)

    # -- helpers for start states -----------------------------------------------------
    def write_hanging_start(self, env, env_ids: torch.Tensor,
                            qpos: torch.Tensor | None = None) -> None:
        """Copy each env's variant's settled hang (or the settled starts ``qpos``
        (len(env_ids), nq)), with the velocity part of the DR."""
        if qpos is None:
            qpos = self.hang.qpos[self.ladder.variant[env_ids]]
        qpos = qpos.clone()
        qvel = torch.zeros(len(env_ids), env.backend.layout.nv, dtype=torch.float64)
        if env.env_cfg.randomization.enabled:
            # Base and joint *position* offsets would unseat the hooks: velocities only.
            perturb_initial_state(qpos, qvel, env.env_cfg.randomization.initial_state, env.gen,
                                  base_axes=(False, False, False), joints=False)
        env.backend.set_state(env_ids, qpos, qvel)

    def out_of_bounds(self, env) -> torch.Tensor:
        """(N,) base outside the variant's clutter-free corridor."""
        box = self.ladder.of_env("corridor")
        x, y = env.base_pos[:, 0], env.base_pos[:, 1]
        return (x < box[:, 0]) | (x > box[:, 1]) | (y < box[:, 2]) | (y > box[:, 3])

    @property
    def fall_height(self) -> float:
        """[m] base below this counts as fallen: the ``fell`` termination's ``height``."""
        return self.config.terminations["fell"].params["height"]

    def fell(self, env) -> torch.Tensor:
        return env.base_pos[:, 2] < self.fall_height
