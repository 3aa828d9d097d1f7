"""Configs of the perceptive student: observation layout and network sizes.

The defaults are the PM-01 brachiation student of the paper (section "Policy
Architecture"): proprioception o^p_t = 23 joint positions + 23 joint velocities
(head yaw excluded) + IMU angular velocity (3) + projected gravity (3) + the
previous action (23) = 75 per frame, 4 frames = 300; command c_t = planar goal
(2) + jump-down trigger (1) = 3; lidar 36 x 35 x 4; 23 actions.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import torch
from tensordict import TensorDict

from sparsetrav.perception.encoders.grid import BRACHIATION_GRID

STUDENT_CLASS_NAME = "sparsetrav.perception.student.model:PerceptiveStudent"
"""What to write as ``class_name`` in an rsl-rl runner config for this student."""


@dataclass(frozen=True)
class StudentObsConfig:
    """Observation groups the student reads and their sizes (units: see the task's obs terms)."""

    proprio_group: str = "proprio"
    command_group: str = "command"
    lidar_group: str = "lidar"
    num_joints: int = 23
    """Actuated joints observed (head yaw excluded): positions and velocities."""
    imu_dim: int = 6
    """IMU angular velocity (3) + projected gravity (3)."""
    num_actions: int = 23
    """Previous action (joint position targets, head yaw excluded)."""
    history: int = 4
    """Frames of proprioception history."""
    command_dim: int = 3
    """Planar goal position (2) + jump-down trigger (1)."""
    grid_shape: tuple[int, int] = BRACHIATION_GRID
    """(A, E) lidar nodes; channels are always (x, y, z, range)."""

    @property
    def frame_dim(self) -> int:
        return 2 * self.num_joints + self.imu_dim + self.num_actions

    @property
    def proprio_dim(self) -> int:
        return self.history * self.frame_dim

    def dummy_observations(self, num_envs: int = 1, generator: torch.Generator | None = None,
                           leading: tuple[int, ...] = ()) -> TensorDict:
        """Random observations of the right shapes ``(*leading, num_envs, ...)``; ~30% of
        lidar nodes invalid (-1), the rest within the [0.3, 1.5] m gate."""
        shape = (*leading, num_envs)
        a, e = self.grid_shape
        dirs = torch.randn(*shape, a, e, 3, generator=generator)
        dirs = dirs / dirs.norm(dim=-1, keepdim=True)
        rng = 0.3 + 1.2 * torch.rand(*shape, a, e, 1, generator=generator)
        lidar = torch.cat([dirs * rng, rng], dim=-1)
        invalid = torch.rand(*shape, a, e, generator=generator) < 0.3
        lidar[invalid] = -1.0
        return TensorDict({
            self.proprio_group: torch.randn(*shape, self.proprio_dim, generator=generator),
            self.command_group: torch.randn(*shape, self.command_dim, generator=generator),
            self.lidar_group: lidar,
        }, batch_size=list(shape))


@dataclass(frozen=True)
class StudentConfig:
    """Network sizes of :class:`~sparsetrav.perception.student.model.PerceptiveStudent`.

    ``model_kwargs()`` gives the keyword arguments of the rsl-rl model class
    (and ``rsl_rl_cfg()`` the dict with ``class_name``), so a runner config and
    this dataclass stay one source.
    """

    obs: StudentObsConfig = field(default_factory=StudentObsConfig)
    encoder: str = "ame2"
    """A registered encoder's name (``sparsetrav plugins --kind encoder``)."""
    encoder_cfg: dict[str, Any] = field(default_factory=dict)
    """Overrides of the encoder's config fields (grid shape and P are filled in)."""
    proprio_hidden_dims: tuple[int, ...] = (256,)
    proprio_embed_dim: int = 112
    command_hidden_dims: tuple[int, ...] = (32,)
    command_embed_dim: int = 16
    """Proprio + command embedding = 128 = the AME-2 query input P."""
    rnn_hidden_dim: int = 256
    rnn_num_layers: int = 1
    hidden_dims: tuple[int, ...] = (256, 128)
    """Action head MLP on the GRU state."""
    activation: str = "elu"
    obs_normalization: bool = True
    """Running mean/std of the 1D groups (proprio, command); the lidar is not normalized."""
    centerline_hidden_dims: tuple[int, ...] = (64,)
    distribution_cfg: dict[str, Any] | None = None
    """rsl-rl output distribution, e.g. {"class_name": "GaussianDistribution", "init_std": 1.0}
    for PPO; None (deterministic) for distillation."""

    def model_kwargs(self) -> dict[str, Any]:
        kwargs = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                  if f.name != "obs"}
        kwargs.update(
            lidar_group=self.obs.lidar_group, command_group=self.obs.command_group,
            proprio_dim=self.obs.proprio_dim, command_dim=self.obs.command_dim,
            encoder_cfg=dict(self.encoder_cfg))
        return kwargs

    def rsl_rl_cfg(self) -> dict[str, Any]:
        """``{"class_name": ..., **model_kwargs()}`` for rsl-rl's ``student``/``actor`` entry."""
        return {"class_name": STUDENT_CLASS_NAME, **self.model_kwargs()}

    def obs_groups(self, obs_set: str = "student") -> dict[str, list[str]]:
        """rsl-rl ``obs_groups`` entry for this student."""
        o = self.obs
        return {obs_set: [o.proprio_group, o.command_group, o.lidar_group]}
