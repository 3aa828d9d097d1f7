"""Traverse: the whole sequence jump-up → brachiate → jump-down, for the student.

One episode starts like :mod:`jump_up` (standing behind the first bar) with a
goal bar drawn from bars ``1 .. n-1``; the command carries the goal and,
once it is reached, the jump-down trigger. A phase detector says at every
step which teacher is active (:attr:`Traverse.phases`, observation group
"phase"); the reward is the active phase's block, exactly as the standalone
teacher computes it, under the names ``<phase>_<term>``. The three blocks'
bookkeeping (closest-approach progress, release latches) restarts when their
phase begins, so progress counts from the phase's first step. Terms keep every
field of the teacher's (per event or per second, forfeited on failure): an episode
that fails hands back the progress it earned, in whichever phases it earned it.

Phase detector (monotonic, one step at most per control step):

1. ``jump_up`` from reset, until the robot *hangs* — both hooks within the
   grasp radius of a bar and loading it (downward force > 1 N), no foot in
   contact — for ``hang_confirm_s`` in a row; then ``brachiate``.
2. ``brachiate`` until the jump-down trigger is on; the task sets it when
   the base is within the brachiate ``goal_radius`` of the goal while
   hanging (an external trigger, :meth:`Traverse.give_trigger`, works too);
   then ``jump_down``.
3. ``jump_down`` to the end of the episode.

Failures: ``fell`` (base below ``fall_height`` in any phase; in ``brachiate``
also a foot down with no hook at a bar), ``stagnation`` (``brachiate`` only),
``out_of_bounds`` (``jump_down`` only). Success (curriculum: ladder height) =
the jump-down stable-landing condition, in the ``jump_down`` phase.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import torch

from sparsetrav.core.env import RewardTerm
from sparsetrav.core.env.reward_terms import build_terms
from sparsetrav.core.env.streak import extend_streak
from sparsetrav.core.env.success import SuccessConfig
from sparsetrav.core.env.terminations import TerminationTermConfig
from sparsetrav.tasks.brachiation.base import LadderTask, LadderTaskConfig
from sparsetrav.tasks.brachiation.brachiate import Brachiate, BrachiateConfig
from sparsetrav.tasks.brachiation.jump_down import JumpDown, JumpDownConfig
from sparsetrav.tasks.brachiation.jump_up import JumpUp, JumpUpConfig
from sparsetrav.tasks.brachiation.success import traverse_landed
from sparsetrav.tasks.brachiation.terminations import traverse_terminations

JUMP_UP, BRACHIATE, JUMP_DOWN = 0, 1, 2


def next_phase(phase: torch.Tensor, hang_steps: torch.Tensor, confirm_steps: int,
               trigger: torch.Tensor) -> torch.Tensor:
    """The phase detector's transition (module docstring): (N,) long phases after this step.

    ``hang_steps`` (N,): consecutive steps hanging; ``trigger`` (N,) bool.
    """
    up = (phase == JUMP_UP) & (hang_steps >= confirm_steps)
    down = (phase == BRACHIATE) & trigger
    return torch.where(up, BRACHIATE, torch.where(down, JUMP_DOWN, phase))


@dataclass(frozen=True)
class TraverseConfig(LadderTaskConfig):
    """The traverse's own ladder (height curriculum) replaces the blocks' ``ladder`` fields;
    everything else of each block (weights, radii, times) comes from its config."""

    episode_length_s: float = 20.0
    hang_confirm_s: float = 0.1
    """Hanging must last this long before ``brachiate`` begins [s]."""
    jump_up: JumpUpConfig = field(default_factory=JumpUpConfig)
    brachiate: BrachiateConfig = field(default_factory=BrachiateConfig)
    jump_down: JumpDownConfig = field(default_factory=JumpDownConfig)
    terminations: dict[str, TerminationTermConfig] = field(
        default_factory=traverse_terminations)
    """The traverse's own (``tasks.brachiation.terminations``): the blocks' rules by phase;
    the blocks' ``terminations`` fields are not read here."""
    success: SuccessConfig = field(default_factory=lambda: SuccessConfig(traverse_landed))
    """Landed upright in the jump-down phase (``tasks.brachiation.success``; the blocks'
    ``success`` fields are not read here)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.hang_confirm_s < 0:
            raise ValueError(f"TraverseConfig.hang_confirm_s={self.hang_confirm_s}: must be "
                             ">= 0 [s]")


class Traverse(LadderTask):
    name = "traverse"
    phases = ("jump_up", "brachiate", "jump_down")
    config: TraverseConfig

    def __init__(self, config: TraverseConfig) -> None:
        super().__init__(config)
        self.blocks = {"jump_up": JumpUp(config.jump_up),
                       "brachiate": Brachiate(config.brachiate),
                       "jump_down": JumpDown(config.jump_down)}

    def setup_task(self, env) -> None:
        for block in self.blocks.values():
            block.shared = self.shared  # one ladder, goal and contact state for all phases
            block.setup_task(env)
        n = env.num_envs
        self.current = torch.zeros(n, dtype=torch.long)
        self.hang_steps = torch.zeros(n, dtype=torch.long)
        self.confirm_steps = round(self.config.hang_confirm_s / env.dt)

    # -- episodes -------------------------------------------------------------------
    def reset(self, env, env_ids: torch.Tensor) -> None:
        self.blocks["jump_up"].reset(env, env_ids)  # variants, standing start, jump-up begin
        variants = self.ladder.variant[env_ids]
        n_bars = self.ladder.num_bars[variants].clamp(min=2)
        u = torch.rand(len(env_ids), generator=env.gen, dtype=torch.float64)
        goal_bar = 1 + (u * (n_bars - 1)).long().clamp(max=n_bars - 2)
        self.goal.reset(env_ids, self.ladder.centres[variants, goal_bar, :2], bar=goal_bar)
        self.current[env_ids] = JUMP_UP
        self.hang_steps[env_ids] = 0

    def give_trigger(self, env_ids: torch.Tensor) -> None:
        """Turn on the jump-down trigger of ``env_ids`` (as an operator would)."""
        self.goal.trigger[env_ids] = True

    def bookkeep(self, env) -> None:
        for block in self.blocks.values():
            block.bookkeep(env)
        self.hang_steps = extend_streak(self.hang_steps, self.contacts.hanging)
        arrived = self.blocks["brachiate"].at_goal_hanging(env)
        self.goal.trigger |= (self.current == BRACHIATE) & arrived
        new = next_phase(self.current, self.hang_steps, self.confirm_steps, self.goal.trigger)
        for phase, name in ((BRACHIATE, "brachiate"), (JUMP_DOWN, "jump_down")):
            entering = torch.nonzero((new == phase) & (self.current != phase)).flatten()
            if len(entering):
                self.blocks[name].begin(env, entering)
        self.current = new

    # -- outputs ----------------------------------------------------------------------
    def phase(self, env) -> torch.Tensor:
        return self.current.clone()

    def reward_terms(self) -> list[RewardTerm]:
        """Each phase block's declared terms (:meth:`reward_configs` of the block, every
        field as the standalone teacher's), named ``<phase>_<term>``, paid only in that
        phase and reading that block's state; then the traverse's own (its ``success``:
        the blocks' success terms are not paid, a traverse succeeds only as a whole)."""
        terms = []
        for index, (name, block) in enumerate(self.blocks.items()):
            own = {k: v for k, v in block.reward_configs().items() if k != "success"}
            terms += build_terms(own, prefix=f"{name}_",
                                 wrap=lambda fn, i=index, b=block: self._in_phase(fn, i, b))
        return terms + build_terms(self.reward_configs())

    def _in_phase(self, fn, index: int, block: LadderTask):
        """``fn`` reading ``block`` as its task (``env.term_env(block)``), paid only by envs
        whose active phase is ``index``."""
        def masked(env) -> torch.Tensor:
            return fn(env.term_env(block)) * (self.current == index)
        masked.__name__ = f"{getattr(fn, '__name__', 'term')}_in_{self.phases[index]}"
        return masked
