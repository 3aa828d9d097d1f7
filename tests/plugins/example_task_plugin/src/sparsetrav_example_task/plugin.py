"""A stepping-stone field: the smallest complete terrain plugin.

It depends only on ``sparsetrav-core``, builds its world through the core
``SceneBuilder`` (never through mujoco directly) and registers itself with one
entry point in its pyproject::

    [project.entry-points.sparsetrav]
    example_task = "sparsetrav_example_task.plugin"
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sparsetrav.core.plugins import TaskSpec, TerrainSpec, hookimpl


@dataclass(frozen=True)
class SteppingStonesConfig:
    count: int = 8  # number of stones
    size: tuple[float, float] = (0.15, 0.30)  # stone edge length range [m]
    height: tuple[float, float] = (0.02, 0.10)  # stone top height range [m]
    spacing: float = 0.45  # distance between stone centres along +x [m]

    def __post_init__(self) -> None:
        if self.count < 1:
            raise ValueError(f"count={self.count}: need at least one stone")
        for field in ("size", "height"):
            lo, hi = getattr(self, field)
            if not 0 < lo <= hi:
                raise ValueError(f"{field}={getattr(self, field)}: need 0 < low <= high")


@dataclass(frozen=True)
class SteppingStonesInfo:
    centers: np.ndarray  # (count, 3) top-centre of each stone, world frame [m]


class SteppingStones:
    def __init__(self, config: SteppingStonesConfig) -> None:
        self.config = config

    def build(self, scene, rng: np.random.Generator) -> SteppingStonesInfo:
        c = self.config
        centers = []
        for i in range(c.count):
            edge = rng.uniform(*c.size)
            top = rng.uniform(*c.height)
            x, y = (i + 1) * c.spacing, rng.uniform(-0.1, 0.1)
            scene.add_box(f"stone_{i}", pos=(x, y, top / 2),
                          half_size=(edge / 2, edge / 2, top / 2))
            centers.append((x, y, top))
        return SteppingStonesInfo(np.asarray(centers))


@hookimpl
def register_terrains():
    return [TerrainSpec(name="stepping_stones", summary="Example plugin: a row of random stones",
                        config=SteppingStonesConfig, factory=SteppingStones)]


@hookimpl
def register_tasks():
    # Imported here: the task module builds on the terrain defined above.
    from sparsetrav_example_task.stone_walk import StoneWalk, StoneWalkConfig
    from sparsetrav_example_task.stone_walk_contract import (
        STONE_WALK_STUDENT,
        STONE_WALK_SUCCESS,
        StonesTable,
    )

    return [TaskSpec(name="stone_walk", summary="Example plugin: walk to a goal among the stones",
                     config=StoneWalkConfig, factory=StoneWalk, success=STONE_WALK_SUCCESS,
                     student=STONE_WALK_STUDENT, suite_part=StonesTable())]
