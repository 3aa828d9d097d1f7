"""Exploration control of a teacher: bounds on the policy's action std, applied every update.

rsl-rl's Gaussian policy learns one state-independent std per action
(``actor.distribution.std_param``, or ``log_std_param`` in log space). With a
small entropy bonus nothing holds it: the four committed teachers' std rose by
~0.25 per 1000 iterations to 1.1-1.7 (single joints 2.1), far beyond the
0.5 they started at. With any bound set, training uses
:class:`~sparsetrav.core.learn.bounded_ppo.BoundedStdPPO`, rsl-rl's PPO that
clamps that parameter into ``[std_min, std_max(it)]`` per action after every
update and when training starts or resumes; ``std_max`` may fall linearly over
iterations (a std schedule) and may differ per joint. The entropy bonus stays
``ppo.entropy_coef``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import torch

ALGORITHM = "sparsetrav.core.learn.bounded_ppo:BoundedStdPPO"


@dataclass(frozen=True)
class ExplorationConfig:
    """Bounds on the per-action std (0 = that bound is off; all 0 = rsl-rl's plain PPO)."""

    std_min: float = 0.0
    """Lower bound of every action's std."""
    std_max: float = 0.0
    """Upper bound of every action's std (at ``schedule_start`` when a schedule is set)."""
    std_max_final: float = 0.0
    """With ``schedule_iterations`` > 0: the upper bound falls (or rises) linearly from
    ``std_max`` to this over ``schedule_iterations`` iterations, then stays."""
    schedule_start: int = 0
    """Iteration of the run at which the schedule begins (a resumed run counts on)."""
    schedule_iterations: int = 0
    joint_std_max: tuple[str, ...] = ()
    """Per-joint upper bounds, "JOINT_NAME=STD" (fixed; they replace the global bound for
    that joint, the schedule included)."""

    def __post_init__(self) -> None:
        for name in ("std_min", "std_max", "std_max_final"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"exploration.{name}={getattr(self, name)!r}: must be >= 0 "
                                 "(0 = off)")
        if self.schedule_iterations < 0 or self.schedule_start < 0:
            raise ValueError("exploration.schedule_iterations/schedule_start must be >= 0")
        if self.schedule_iterations and not (self.std_max > 0 and self.std_max_final > 0):
            raise ValueError("exploration.schedule_iterations needs std_max and std_max_final "
                             "(the bound's first and last value)")
        for bound in (self.std_max, self.std_max_final):
            if bound and self.std_min > bound:
                raise ValueError(f"exploration.std_min={self.std_min} above an upper bound "
                                 f"({bound})")
        self.joint_bounds()  # parse errors now, not at the first update

    @property
    def enabled(self) -> bool:
        return bool(self.std_min or self.std_max or self.joint_std_max)

    def joint_bounds(self) -> dict[str, float]:
        out = {}
        for entry in self.joint_std_max:
            name, sep, value = entry.partition("=")
            try:
                std = float(value)
            except ValueError:
                std = math.nan
            if not sep or not name.strip() or not std > 0:
                raise ValueError(f"exploration.joint_std_max entry {entry!r}: use "
                                 "JOINT_NAME=STD with STD > 0")
            out[name.strip()] = std
        return out

    def upper(self, iteration: int) -> float:
        """The global upper bound at ``iteration`` (inf when off)."""
        if not self.std_max:
            return math.inf
        if not self.schedule_iterations:
            return self.std_max
        frac = min(max(iteration - self.schedule_start, 0) / self.schedule_iterations, 1.0)
        return self.std_max + (self.std_max_final - self.std_max) * frac

    def bounds(self, iteration: int, joints: list[str]) -> tuple[torch.Tensor, torch.Tensor]:
        """(A,) lower and upper std bounds of the actions driving ``joints`` at ``iteration``."""
        per_joint = self.joint_bounds()
        unknown = sorted(set(per_joint) - set(joints))
        if unknown:
            raise ValueError(f"exploration.joint_std_max names {unknown}, not action joints "
                             f"of this env ({joints})")
        upper = torch.tensor([per_joint.get(j, self.upper(iteration)) for j in joints],
                             dtype=torch.float64)
        lower = torch.full_like(upper, self.std_min).minimum(upper)
        return lower, upper


def algorithm_config(exploration: ExplorationConfig) -> dict:
    """What :meth:`TrainConfig.rsl_rl` adds to the algorithm dict: nothing when off."""
    if not exploration.enabled:
        return {}
    return {"class_name": ALGORITHM, "exploration": asdict(exploration)}
