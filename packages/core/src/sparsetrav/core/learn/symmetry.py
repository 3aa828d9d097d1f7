"""Left/right symmetry in PPO through rsl-rl's symmetry extension (``symmetry_cfg``).

With ``symmetry.enabled`` every mini-batch gets its mirrored copy appended
(``use_data_augmentation``: rsl-rl repeats advantages, returns and old log
probabilities for it) and/or a loss on the policy's disagreement with its
mirror (``use_mirror_loss``). The mirror of each observation group and of the
actions is the env's :class:`~sparsetrav.core.env.mirror.EnvMirror` (the task
supplies its groups). Off by default: the algorithm dict is then unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDict

AUGMENTATION = "sparsetrav.core.learn.symmetry:augment"


@dataclass(frozen=True)
class SymmetryConfig:
    """rsl-rl's symmetry settings (``enabled=False``: no symmetry at all)."""

    enabled: bool = False
    use_data_augmentation: bool = True
    """Append the mirrored samples to every mini-batch (policy and value losses on both)."""
    use_mirror_loss: bool = False
    """Add ``mirror_loss_coeff`` × MSE(policy mean of mirrored obs, mirrored policy mean)."""
    mirror_loss_coeff: float = 0.0

    def __post_init__(self) -> None:
        if self.mirror_loss_coeff < 0:
            raise ValueError(f"symmetry.mirror_loss_coeff={self.mirror_loss_coeff}: must be >= 0")
        if self.enabled and not (self.use_data_augmentation or self.use_mirror_loss):
            raise ValueError("symmetry.enabled with neither use_data_augmentation nor "
                             "use_mirror_loss does nothing; turn one on or disable symmetry")


def algorithm_config(symmetry: SymmetryConfig) -> dict:
    """What :meth:`TrainConfig.rsl_rl` adds to the algorithm dict: nothing when off."""
    if not symmetry.enabled:
        return {}
    return {"symmetry_cfg": {"data_augmentation_func": AUGMENTATION,
                             "use_data_augmentation": symmetry.use_data_augmentation,
                             "use_mirror_loss": symmetry.use_mirror_loss,
                             "mirror_loss_coeff": symmetry.mirror_loss_coeff}}


def augment(env, obs: TensorDict | None = None,
            actions: torch.Tensor | None = None) -> tuple[TensorDict | None, torch.Tensor | None]:
    """rsl-rl's ``data_augmentation_func``: (2B, ...) originals then their mirrors.

    ``obs`` is a (B,) TensorDict of the env's groups, ``actions`` (B, A); either may be
    None and is then returned as None.
    """
    mirror = env.mirror
    obs_out = None if obs is None else torch.cat([obs, mirror.observations(obs)], dim=0)
    act_out = None if actions is None else torch.cat([actions, mirror.action(actions)], dim=0)
    return obs_out, act_out


def check_env(env) -> None:
    """Fail now, naming the group, when ``env``'s task cannot mirror one of its observations."""
    augment(env, env.get_observations()[:1], torch.zeros(1, env.num_actions,
                                                         device=env.device))
