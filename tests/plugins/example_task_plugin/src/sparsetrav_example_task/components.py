"""A student encoder and an actuator-limit model: the smallest plugins of those two kinds.

Registered by the distribution's second entry point::

    [project.entry-points.sparsetrav]
    example_components = "sparsetrav_example_task.components"

and then chosen by name: ``sparsetrav distill --encoder mean_pool`` (or
``encoder=mean_pool`` in a distill config) and ``--actuator-model torque_cap``
(or ``env.actuator_models=[torque_cap]``, its limit by
``env.actuator_model_overrides=[torque_cap.limit_nm=4.0]``).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn

from sparsetrav.core.actuation import TorqueLimitModel
from sparsetrav.core.plugins import ActuatorModelSpec, EncoderSpec, hookimpl


@dataclass(frozen=True)
class MeanPoolConfig:
    features: int = 8  # F, the feature width the student's GRU reads


class MeanPoolEncoder(nn.Module):
    """``(grid (B, A, E, 4), proprio ignored) -> (B, F)``: a linear map of the mean of the
    valid nodes' (x, y, z, range) and of the valid fraction."""

    uses_proprio = False

    def __init__(self, cfg: MeanPoolConfig) -> None:
        super().__init__()
        self.feature_dim = cfg.features
        self.linear = nn.Linear(5, cfg.features)

    def forward(self, grid: torch.Tensor, proprio: torch.Tensor | None = None) -> torch.Tensor:
        valid = (grid[..., 3:4] > 0.0).to(grid.dtype)  # an invalid node holds -1 everywhere
        count = valid.sum(dim=(1, 2))  # (B, 1)
        mean = (grid * valid).sum(dim=(1, 2)) / count.clamp(min=1.0)  # (B, 4)
        fraction = count / (grid.shape[1] * grid.shape[2])
        return self.linear(torch.cat([mean, fraction], dim=-1))


@dataclass(frozen=True)
class TorqueCapParams:
    enabled: bool = True
    limit_nm: float = 5.0  # |tau| bound on every joint [N·m]

    def __post_init__(self) -> None:
        if not self.limit_nm > 0:
            raise ValueError(f"torque_cap.limit_nm={self.limit_nm}: use a positive bound")


class TorqueCap(TorqueLimitModel):
    """``tau <- clamp(tau, -limit_nm, limit_nm)`` on every joint and substep.

    ``seen`` holds the torque the stage was given at the latest substep, so a test
    can check the stage against its formula.
    """

    params_type = TorqueCapParams

    def _allocate(self) -> None:
        self.seen = self._zeros(self.num_envs, self.num_joints)

    def _refresh(self) -> None:
        pass  # no derived coefficients

    def reset(self, env_ids=None) -> None:
        pass  # stateless

    def limit(self, tau: torch.Tensor, q: torch.Tensor, qd: torch.Tensor) -> None:
        self.seen.copy_(tau)
        tau.clamp_(-self.params.limit_nm, self.params.limit_nm)


@hookimpl
def register_encoders():
    return [EncoderSpec(name="mean_pool", summary="Example plugin: mean of the valid lidar "
                        "nodes, one linear layer", config=MeanPoolConfig, factory=MeanPoolEncoder)]


@hookimpl
def register_actuator_models():
    return [ActuatorModelSpec(name="torque_cap", summary="Example plugin: |tau| <= limit_nm "
                              "on every joint", config=TorqueCapParams, factory=TorqueCap)]
