"""Per-action-joint scales: ``task.action_scale`` everywhere but where
``task.joint_action_scale`` names a joint ("JOINT_NAME=SCALE").

Why per joint: one scale for every joint ties the reach of exploration to the
finest joint. The hook's release is a 90° forearm-roll turn (paper, "Passive
Hook End-Effectors"); at 0.25 rad per unit of action that is an action of 6.3,
which a Gaussian policy of std 0.5 never samples, so no release is ever seen.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch


def action_scales(base: float, entries: Sequence[str], action_joints: Sequence[str]
                  ) -> torch.Tensor:
    """(A,) float64 radians of target per unit of action, in action order."""
    scales = torch.full((len(action_joints),), float(base), dtype=torch.float64)
    for entry in entries:
        name, sep, value = str(entry).partition("=")
        name = name.strip()
        if not sep:
            raise ValueError(f"task.joint_action_scale entry {entry!r}: write JOINT_NAME=SCALE")
        if name not in action_joints:
            raise ValueError(f"task.joint_action_scale names {name!r}, not an action joint; "
                             f"choose from {list(action_joints)}")
        try:
            scale = float(value)
        except ValueError:
            raise ValueError(f"task.joint_action_scale entry {entry!r}: SCALE must be a number "
                             "[rad per unit of action]") from None
        if not scale > 0:
            raise ValueError(f"task.joint_action_scale entry {entry!r}: SCALE must be > 0")
        scales[list(action_joints).index(name)] = scale
    return scales
