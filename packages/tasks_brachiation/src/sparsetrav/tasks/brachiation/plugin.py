"""sparsetrav plugin of the brachiation package: the monkey-bar ladder terrain and its tasks."""

from __future__ import annotations

from sparsetrav.core.plugins import TaskSpec, TerrainSpec, hookimpl
from sparsetrav.tasks.brachiation.brachiate import Brachiate, BrachiateConfig
from sparsetrav.tasks.brachiation.contract import (
    BRACHIATE_SUCCESS,
    JUMP_DOWN_SUCCESS,
    JUMP_UP_SUCCESS,
    TRAVERSE_STUDENT,
)
from sparsetrav.tasks.brachiation.jump_down import JumpDown, JumpDownConfig
from sparsetrav.tasks.brachiation.jump_up import JumpUp, JumpUpConfig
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


@hookimpl
def register_tasks() -> list[TaskSpec]:
    return [
        TaskSpec(name="jump_up",
                 summary="teacher: from standing under the ladder, jump and hang by both hooks "
                         "(contact targets; height curriculum)",
                 config=JumpUpConfig, factory=JumpUp, success=JUMP_UP_SUCCESS),
        TaskSpec(name="brachiate",
                 summary="teacher: hanging, swing bar to bar to a planar goal (spacing up / "
                         "width down curriculum)",
                 config=BrachiateConfig, factory=Brachiate, success=BRACHIATE_SUCCESS),
        TaskSpec(name="jump_down",
                 summary="teacher: hanging, release on the trigger and land upright (height "
                         "curriculum)",
                 config=JumpDownConfig, factory=JumpDown, success=JUMP_DOWN_SUCCESS),
        TaskSpec(name="traverse",
                 summary="student: jump-up -> brachiate -> jump-down with a phase detector "
                         "choosing the active teacher and reward block",
                 config=TraverseConfig, factory=Traverse, student=TRAVERSE_STUDENT),
    ]
