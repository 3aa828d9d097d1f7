"""The command part of a policy's observation, from the fields its metadata names.

The ladder tasks' student command is ``(goal_x, goal_y, trigger)``: the goal
relative to the base, turned into the base's yaw frame [m], and the jump-down
trigger (0/1) (``sparsetrav.tasks.brachiation.commands``). A deploy loop has
no task object, only the metadata's ``observation.command`` list, the base
pose from odometry and the operator's goal, so the formula lives here, in
core, where both sides can reach it; the deploy tests check it against the
traverse env's own command.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch

from sparsetrav.core.env.proprio import quat_yaw
from sparsetrav.core.policy.metadata import MetadataError

COMMAND_FIELDS = ("goal_x", "goal_y", "trigger")
"""Command fields a deploy loop can fill (metadata ``observation.command`` names)."""


def check_command_layout(layout: Sequence[dict]) -> None:
    """Refuse a command layout with fields this module cannot fill."""
    unknown = [f.get("name") for f in layout if f.get("name") not in COMMAND_FIELDS
               or int(f.get("size", 0)) != 1]
    if unknown:
        raise MetadataError(f"metadata.observation.command has fields {unknown} that a deploy "
                            f"loop cannot fill; it knows {list(COMMAND_FIELDS)} (size 1 each)")


def goal_command(layout: Sequence[dict], goal_xy: torch.Tensor, base_pos: torch.Tensor,
                 base_quat: torch.Tensor, trigger: torch.Tensor) -> torch.Tensor:
    """(N, C) float64 command in the order of ``layout`` (metadata ``observation.command``).

    Args:
        goal_xy: (N, 2) goal in the odometry (world) frame [m].
        base_pos: (N, 3) base position, same frame [m]; base_quat: (N, 4) (w, x, y, z).
        trigger: (N,) bool or 0/1, the jump-down trigger.
    """
    rel = goal_xy.double() - base_pos[:, :2].double()
    yaw = quat_yaw(base_quat.double())
    c, s = torch.cos(yaw), torch.sin(yaw)
    values = {"goal_x": c * rel[:, 0] + s * rel[:, 1], "goal_y": -s * rel[:, 0] + c * rel[:, 1],
              "trigger": trigger.double()}
    try:
        return torch.stack([values[f["name"]] for f in layout], dim=1)
    except KeyError:
        check_command_layout(layout)
        raise
