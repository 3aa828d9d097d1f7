"""sparsetrav plugin of the brachiation package: the monkey-bar ladder terrain and its tasks."""

from __future__ import annotations

from sparsetrav.core.plugins import BackendParity, TaskSpec, TerrainSpec, hookimpl
from sparsetrav.tasks.brachiation.brachiate import Brachiate, BrachiateConfig
from sparsetrav.tasks.brachiation.contract import (
    BRACHIATE_SUCCESS,
    JUMP_DOWN_SUCCESS,
    JUMP_UP_SUCCESS,
    TRAVERSE_STUDENT,
)
from sparsetrav.tasks.brachiation.jump_down import JumpDown, JumpDownConfig
from sparsetrav.tasks.brachiation.jump_up import JumpUp, JumpUpConfig
from sparsetrav.tasks.brachiation.suite_part import TraverseTable
from sparsetrav.tasks.brachiation.terrain.ladder import LadderConfig, LadderTerrain
from sparsetrav.tasks.brachiation.traverse import Traverse, TraverseConfig


@hookimpl
def register_terrains() -> list[TerrainSpec]:
    return [
        TerrainSpec(
            name="ladder",
            summary="procedural monkey-bar ladder (bar radius, width, spacing, height, tilt "
                    "randomized; height or spacing/width curriculum) with scattered clutter",
            config=LadderConfig,
            factory=LadderTerrain,
        )
    ]


# Against the CPU backend on warp (tests/core/test_warp_backend.py has the measurements):
# mujoco_warp's contact manifolds differ from MuJoCo's for box-box and cylinder-box
# edges (hooks on bars, feet on posts), a per-step gap of ~4e-4 while hanging that the
# dynamics amplify, so the comparison re-syncs every 10 control steps. Measured within a
# window: brachiate 1.25e-2, jump_down 7.4e-3; the tasks that start beside the posts
# 7.2e-2 (jump_up) and 5.2e-2 (traverse), seed-sensitive up to 0.28. Four terrain
# variants on one curriculum level, so the two compared envs draw different ones.
_TERRAIN = ("task.terrain_variants=4", "task.terrain_levels=1")
_HANGING = BackendParity(window=10, max_dqpos=0.1, overrides=_TERRAIN)
_BESIDE_POSTS = BackendParity(window=10, max_dqpos=0.5, overrides=_TERRAIN)


@hookimpl
def register_tasks() -> list[TaskSpec]:
    return [
        TaskSpec(name="jump_up",
                 summary="teacher: from standing under the ladder, jump and hang by both hooks "
                         "(contact targets; height curriculum)",
                 config=JumpUpConfig, factory=JumpUp, backend_parity=_BESIDE_POSTS,
                 success=JUMP_UP_SUCCESS),
        TaskSpec(name="brachiate",
                 summary="teacher: hanging, swing bar to bar to a planar goal (spacing up / "
                         "width down curriculum)",
                 config=BrachiateConfig, factory=Brachiate, backend_parity=_HANGING,
                 success=BRACHIATE_SUCCESS),
        TaskSpec(name="jump_down",
                 summary="teacher: hanging, release on the trigger and land upright (height "
                         "curriculum)",
                 config=JumpDownConfig, factory=JumpDown, backend_parity=_HANGING,
                 success=JUMP_DOWN_SUCCESS),
        TaskSpec(name="traverse",
                 summary="student: jump-up -> brachiate -> jump-down with a phase detector "
                         "choosing the active teacher and reward block",
                 config=TraverseConfig, factory=Traverse,
                 backend_parity=_BESIDE_POSTS, student=TRAVERSE_STUDENT,
                 suite_part=TraverseTable()),
    ]
