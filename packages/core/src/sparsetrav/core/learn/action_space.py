"""A policy's action space: which joints its actions drive and how they become targets.

target_j = offset_j + scale_j · action_j for the action joints (the env's rule).
Teachers of different tasks may use different offsets (jump-up stands at zero
action, the hanging tasks tuck the legs), so a teacher's actions are mapped
into the student's space before they serve as labels: the same joint targets,
expressed in the student's offset and scale. Each ``sparsetrav train`` run
writes its action space to ``action_space.json``.
"""

from __future__ import annotations

import json
import pathlib
from dataclasses import dataclass

import torch

from sparsetrav.core.policy.metadata import per_joint_scale

ACTION_SPACE_FILE = "action_space.json"


@dataclass(frozen=True)
class ActionSpace:
    joints: tuple[str, ...]
    """Names of the action joints, in action order."""
    offset: tuple[float, ...]
    """Joint targets at zero action [rad], one per action joint."""
    scale: tuple[float, ...]
    """Radians of target per unit of action, one per action joint (runs written before
    per-joint scales stored one float: :meth:`load` repeats it)."""

    def __post_init__(self) -> None:
        scale = per_joint_scale(self.scale, len(self.joints))
        if len(scale) != len(self.joints) or len(self.offset) != len(self.joints):
            raise ValueError(f"ActionSpace: {len(self.joints)} joints but {len(self.offset)} "
                             f"offsets and {len(scale)} scales; give one of each per joint")
        object.__setattr__(self, "scale", scale)

    @classmethod
    def of_env(cls, env) -> ActionSpace:
        idx = env.ids.action_joints
        names = env.pipeline.joints.names
        return cls(tuple(names[int(i)] for i in idx),
                   tuple(float(v) for v in env.action_offset[idx]),
                   tuple(float(v) for v in env.action_scale))

    def save(self, run_dir: pathlib.Path) -> pathlib.Path:
        path = pathlib.Path(run_dir) / ACTION_SPACE_FILE
        path.write_text(json.dumps({"joints": list(self.joints), "offset": list(self.offset),
                                    "scale": list(self.scale)}, indent=1))
        return path

    @classmethod
    def load(cls, run_dir: pathlib.Path) -> ActionSpace | None:
        """The run's action space, or None for runs written before it was recorded."""
        path = pathlib.Path(run_dir) / ACTION_SPACE_FILE
        if not path.is_file():
            return None
        raw = json.loads(path.read_text())
        scale = raw["scale"]
        return cls(tuple(raw["joints"]), tuple(raw["offset"]),
                   tuple(scale) if isinstance(scale, list) else float(scale))

    def to(self, other: ActionSpace, actions: torch.Tensor) -> torch.Tensor:
        """``actions`` (N, A) of this space as the actions of ``other`` (same targets)."""
        if self.joints != other.joints:
            raise ValueError(f"action spaces drive different joints: {list(self.joints)} vs "
                             f"{list(other.joints)}; teacher and student need the same robot")
        src = torch.tensor(self.offset, dtype=actions.dtype)
        dst = torch.tensor(other.offset, dtype=actions.dtype)
        src_scale = torch.tensor(self.scale, dtype=actions.dtype)
        dst_scale = torch.tensor(other.scale, dtype=actions.dtype)
        return (src - dst + src_scale * actions) / dst_scale
