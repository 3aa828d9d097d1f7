"""Per-joint actuator errors drawn at reset: torque scale and bias, motor zero offset.

Paper, table "Domain randomization", block "Actuation (reset)": torque scale
(0.95, 1.05), torque bias ±1 N·m and motor zero offset ±0.035 rad, all joints.

* ``zero_offset`` δ: the encoder's zero is off, so the PD sees ``q + δ``.
* ``torque_scale`` s and ``torque_bias`` b: delivered torque ``s τ + b``, where τ
  is the envelope-limited command. Placed after the envelope (the drive limits
  the current it commands from the measured speed and bus voltage; s is the
  torque-constant error of that current, b an unmodelled offset) and before
  the effort clip, so the applied torque never leaves ±effort_limit, whatever
  the draw.

Neutral (and what ``enabled=False`` gives exactly): s = 1, b = 0, δ = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from sparsetrav.core.actuation._checks import check_fields
from sparsetrav.core.actuation.base import ActuatorLimitModel, EnvIds


@dataclass(frozen=True)
class ActuatorOffsetsParams:
    """Nominal (reset) values of the per-env actuator errors.

    Attributes:
        enabled: when false the pipeline skips this model (s = 1, b = 0, δ = 0).
        torque_scale: nominal torque scale s. 1.
        torque_bias: nominal torque bias b, N·m. 0.
        zero_offset: nominal motor zero offset δ, rad. 0.
    """

    enabled: bool = True
    torque_scale: float = 1.0
    torque_bias: float = 0.0
    zero_offset: float = 0.0

    def __post_init__(self) -> None:
        check_fields(self, positive=("torque_scale",))
        for name in ("torque_bias", "zero_offset"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"ActuatorOffsetsParams.{name} must be a number, got {value!r}")


class ActuatorOffsets(ActuatorLimitModel):
    """Batched torque scale / bias and encoder zero offset.

    Attributes:
        torque_scale: ``(N, J)`` s.
        torque_bias: ``(N, J)`` b, N·m.
        zero_offset: ``(N, J)`` δ, rad.
    """

    params_type = ActuatorOffsetsParams
    per_env_parameter_names = ("torque_scale", "torque_bias", "zero_offset")
    positive_parameters = frozenset({"torque_scale"})

    def _allocate(self) -> None:
        n, j, p = self.num_envs, self.num_joints, self.params
        self.torque_scale = self._full((n, j), p.torque_scale)
        self.torque_bias = self._full((n, j), p.torque_bias)
        self.zero_offset = self._full((n, j), p.zero_offset)

    def _refresh(self) -> None:
        """Nothing derived."""

    def reset(self, env_ids: EnvIds = None) -> None:
        """Stateless: the errors are parameters, redrawn by the reset event."""

    def apply_torque_error(self, tau: torch.Tensor) -> torch.Tensor:
        """``s τ + b`` in place on ``tau`` ``(N, J)`` N·m (unchanged when disabled)."""
        if not self.enabled:
            return tau
        return torch.addcmul(self.torque_bias, tau, self.torque_scale, out=tau)
