"""Actuation delay: the PD acts on the joint targets of ``steps`` control steps ago.

A model extension (sysid effect ``actuation_delay``), not in the paper's
pipeline: a real robot's targets reach the drives through a bus and a driver
loop, a fixed number of control periods late. Neutral: ``steps = 0`` (the
pipeline then never touches the history, so the baseline is bit-identical).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from sparsetrav.core.actuation.base import ActuatorLimitModel, EnvIds, resolve_env_ids

MAX_DELAY_STEPS = 10
"""Longest delay the history holds, control steps (0.2 s at 50 Hz)."""


@dataclass(frozen=True)
class ActuationDelayParams:
    """Attributes:
        enabled: when false no delay acts.
        steps: delay in control steps, 0..MAX_DELAY_STEPS. 0.
    """

    enabled: bool = True
    steps: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.enabled, bool):
            raise TypeError(f"ActuationDelayParams.enabled must be a bool, got {self.enabled!r}")
        if (isinstance(self.steps, bool) or not isinstance(self.steps, int)
                or not 0 <= self.steps <= MAX_DELAY_STEPS):
            raise ValueError(f"ActuationDelayParams.steps must be an int in [0, "
                             f"{MAX_DELAY_STEPS}], got {self.steps!r}")


class ActuationDelay(ActuatorLimitModel):
    """Ring of the last ``steps + 1`` filtered targets per env.

    Attributes:
        history: ``(steps + 1, N, J)`` rad; ``history[0]`` is the newest.
    """

    params_type = ActuationDelayParams
    state_names = ("history",)

    @property
    def active(self) -> bool:
        return self.enabled and self.params.steps > 0

    def _allocate(self) -> None:
        depth = self.params.steps + 1
        self.history = self.joints.default_pos.expand(depth, self.num_envs, -1).clone()

    def _refresh(self) -> None:
        if self.history.shape[0] != self.params.steps + 1:
            self._allocate()

    def reset(self, env_ids: EnvIds = None) -> None:
        self.history[:, resolve_env_ids(env_ids)] = self.joints.default_pos

    def push(self, targets: torch.Tensor) -> torch.Tensor:
        """Store ``targets`` ``(N, J)`` and return the ones ``steps`` control steps old."""
        self.history = torch.roll(self.history, 1, dims=0)
        self.history[0] = targets
        return self.history[-1]
