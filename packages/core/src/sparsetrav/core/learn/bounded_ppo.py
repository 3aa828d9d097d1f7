"""rsl-rl's PPO with the action std kept inside :class:`ExplorationConfig`'s bounds.

The std is the Gaussian policy's state-independent parameter
(``actor.distribution.std_param``, or ``log_std_param`` in log space); it is
clamped after every update and when training starts or resumes
(:meth:`BoundedStdPPO.begin`, called by the runner), so a checkpoint's std is
bounded before its first rollout without editing the checkpoint.
"""

from __future__ import annotations

import torch
from rsl_rl.algorithms import PPO

from sparsetrav.core.learn.exploration import ExplorationConfig


class BoundedStdPPO(PPO):
    """rsl-rl's PPO with the action std kept inside :class:`ExplorationConfig`'s bounds.

    Attributes: iteration (the run's iteration of the next update), joints (action
    joint names, in action order).
    """

    def __init__(self, *args, exploration: dict | None = None, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.exploration = ExplorationConfig(**{
            k: tuple(v) if isinstance(v, list) else v for k, v in (exploration or {}).items()})
        self.iteration = 0
        self.joints = [f"action_{i}" for i in range(self._std_parameter().numel())]

    @staticmethod
    def construct_algorithm(obs, env, cfg: dict, device: str) -> BoundedStdPPO:
        alg = PPO.construct_algorithm(obs, env, cfg, device)
        ids = getattr(env, "ids", None)
        if ids is not None:
            names = env.pipeline.joints.names
            alg.joints = [names[int(i)] for i in ids.action_joints]
        return alg

    @property
    def _distribution(self):
        return getattr(self, "_raw_actor", self.actor).distribution

    def _std_parameter(self) -> torch.nn.Parameter:
        dist = self._distribution
        return dist.std_param if dist.std_type == "scalar" else dist.log_std_param

    def begin(self, iteration: int) -> None:
        """Training starts (or resumes) at ``iteration``: bound the std now."""
        self.iteration = iteration
        self.apply_bounds()

    def apply_bounds(self) -> None:
        """Clamp the std parameter into this iteration's bounds (in place)."""
        lower, upper = self.exploration.bounds(self.iteration, self.joints)
        param = self._std_parameter()
        lower, upper = lower.to(param), upper.to(param)
        with torch.no_grad():
            if self._distribution.std_type == "scalar":
                param.copy_(param.clamp(lower, upper))
            else:
                param.copy_(param.clamp(lower.clamp(min=1e-12).log(), upper.log()))
        dist = self._distribution
        if getattr(dist, "_distribution", None) is not None:
            # The runner logs the std of the last distribution built: rebuild it bounded.
            with torch.no_grad():
                dist.update(dist.mean)

    def update(self) -> dict[str, float]:
        losses = super().update()
        self.iteration += 1
        self.apply_bounds()
        return losses
