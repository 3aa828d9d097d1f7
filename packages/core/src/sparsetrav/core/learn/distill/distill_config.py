"""Settings of ``sparsetrav distill``: teachers, the three stages, the student, the env."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from sparsetrav.core.learn.train_config import PPOConfig
from sparsetrav.core.plugins.choices import check_registered

STUDENT_CLASS = "sparsetrav.perception.student.model:PerceptiveStudent"
CENTERLINE_LOSS = "sparsetrav.perception.student.centerline:centerline_loss"
STUDENT_GROUPS = ("proprio", "command", "lidar")  # the student never sees "privileged"
CRITIC_GROUPS = ("proprio", "command", "privileged", "phase")


@dataclass(frozen=True)
class BCAnchorConfig:
    """Weight of the BC anchor in stage iii at its k-th update (k = 0, 1, ...):

    * ``linear``:      w(k) = w0 · max(0, 1 - k / K)
    * ``exponential``: w(k) = w0 · gamma^k for k < K, 0 from k = K on
    * ``constant``:    w(k) = w0

    K = ``decay_iterations``. Stage ii (critic warmup) always uses ``warmup_weight``.
    """

    schedule: str = "linear"
    w0: float = 1.0
    decay_iterations: int = 100
    gamma: float = 0.95
    warmup_weight: float = 1.0

    def __post_init__(self) -> None:
        if self.schedule not in ("linear", "exponential", "constant"):
            raise ValueError(f"bc.schedule={self.schedule!r}: one of linear, exponential, "
                             "constant")
        if self.decay_iterations < 1 or self.w0 < 0 or not 0 < self.gamma <= 1:
            raise ValueError("bc: need decay_iterations >= 1, w0 >= 0, 0 < gamma <= 1")

    def weight(self, k: int) -> float:
        if self.schedule == "constant":
            return self.w0
        if self.schedule == "linear":
            return self.w0 * max(0.0, 1.0 - k / self.decay_iterations)
        return self.w0 * math.pow(self.gamma, k) if k < self.decay_iterations else 0.0


@dataclass(frozen=True)
class DistillPPOConfig(PPOConfig):
    """rsl-rl PPO settings of stages ii and iii (stage ii forces an unclipped value loss,
    no surrogate, no entropy bonus and a fixed learning rate): the teachers' PPO
    settings with a smaller learning rate and no entropy bonus (the student starts
    from imitation, not from scratch)."""

    learning_rate: float = 1e-4
    entropy_coef: float = 0.0
    use_clipped_value_loss: bool = True


@dataclass(frozen=True)
class DistillConfig:
    task: str = ""
    """The registered student task (one that declares ``TaskSpec.student``); required
    (``sparsetrav distill --task`` sets it; core has no default task)."""
    teachers: dict[str, str] = field(default_factory=dict)
    """Phase name -> teacher run folder (``sparsetrav train``). A single-phase task takes
    its teacher under the task's name or its phase's name."""
    num_envs: int = 64
    seed: int = 0
    num_steps_per_env: int = 24
    """Rollout length per iteration [control steps]."""
    distill_iterations: int = 200
    """Stage i (DAgger BC) iterations."""
    warmup_iterations: int = 20
    """Stage ii (critic warmup) iterations."""
    ppo_iterations: int = 200
    """Stage iii (regularized PPO) iterations."""
    save_interval: int = 50
    """Iterations between checkpoints (each stage also saves at its end)."""
    # -- stage i
    distill_learning_rate: float = 1e-3
    distill_epochs: int = 1
    gradient_length: int = 8
    """Truncated BPTT: steps accumulated per backward pass (divides num_steps_per_env)."""
    distill_max_grad_norm: float = 1.0
    # -- stages ii, iii
    ppo: DistillPPOConfig = field(default_factory=DistillPPOConfig)
    bc: BCAnchorConfig = field(default_factory=BCAnchorConfig)
    value_weight_clip: tuple[float, float] = (1e-3, 1e3)
    """Bounds on 1 / Var(returns of a phase) [1/return²] before normalization."""
    critic_hidden: tuple[int, ...] = (256, 128, 128)
    # -- student
    encoder: str = "ame2"
    """The student's lidar encoder: a registered encoder's name (``sparsetrav plugins --kind
    encoder``; perception registers ame2, cnn, mlp and blind, a plugin may add more)."""
    aux_centerline: bool = True
    aux_weight: float = 1.0
    """Weight of the centerline loss (all stages); needs the task's "aux" group."""
    student_init_std: float = 0.2
    """Action std of the student's Gaussian once PPO samples from it (stages ii, iii)."""
    student_class: str = STUDENT_CLASS
    student_kwargs: dict[str, Any] = field(default_factory=dict)
    """Overrides of the student's keyword arguments (e.g. rnn_hidden_dim, encoder_cfg)."""
    aux_loss: str = CENTERLINE_LOSS
    # -- env
    task_overrides: tuple[str, ...] = ()
    env_overrides: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.num_envs < 1 or self.num_steps_per_env < 1:
            raise ValueError("num_envs and num_steps_per_env must be >= 1")
        for name in ("distill_iterations", "warmup_iterations", "ppo_iterations"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name}={getattr(self, name)}: must be >= 0")
        if self.gradient_length < 1:
            raise ValueError("gradient_length must be >= 1")
        rl = self.ppo_iterations + self.warmup_iterations > 0
        if rl and self.num_envs < self.ppo.num_mini_batches:
            raise ValueError(f"num_envs={self.num_envs} < ppo.num_mini_batches="
                             f"{self.ppo.num_mini_batches}: the recurrent mini-batches split envs")
        lo, hi = self.value_weight_clip
        if not 0 < lo <= hi:
            raise ValueError(f"value_weight_clip={self.value_weight_clip}: need 0 < lo <= hi")
        check_registered("encoder", self.encoder, "encoder")
