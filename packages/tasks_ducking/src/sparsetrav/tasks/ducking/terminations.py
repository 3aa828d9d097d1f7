"""The ducking task's terminations, declared as its config's ``terminations``
(:mod:`sparsetrav.core.env.terminations`): both are falls.

| name | ends the episode when | params |
|---|---|---|
| base_too_low | base z below ``min_height`` [m] | min_height = 0.3 |
| torso_tilt | torso z axis more than ``max_tilt`` [rad] from vertical | max_tilt = 1.0 |
"""

from __future__ import annotations

import torch

from sparsetrav.core.env.term_env import TermEnv
from sparsetrav.core.env.terminations import TerminationTermConfig


def tilt_angle(quat: torch.Tensor) -> torch.Tensor:
    """(N,) angle [rad] between a body's z axis and world z, from (N, 4) (w, x, y, z)."""
    _, x, y, _ = quat.unbind(dim=1)
    cos = (1.0 - 2.0 * (x * x + y * y)).clamp(-1.0, 1.0)  # R[2, 2]
    return torch.acos(cos)


def base_too_low(env: TermEnv, min_height: float) -> torch.Tensor:
    return env.base_pos[:, 2] < min_height


def torso_tilt(env: TermEnv, max_tilt: float) -> torch.Tensor:
    return tilt_angle(env.backend.xquat[:, env.ids.torso]) > max_tilt


def ducking_terminations() -> dict[str, TerminationTermConfig]:
    """The ducking terminations (module docstring), in logging order."""
    return {
        "base_too_low": TerminationTermConfig(base_too_low, params={"min_height": 0.3}),
        "torso_tilt": TerminationTermConfig(torso_tilt, params={"max_tilt": 1.0}),
    }


#: The retired flat keys of the two thresholds and the params they set.
TERMINATION_ALIASES: dict[str, tuple[str, ...]] = {
    "min_base_height": ("terminations.base_too_low.params.min_height",),
    "max_tilt": ("terminations.torso_tilt.params.max_tilt",),
}
