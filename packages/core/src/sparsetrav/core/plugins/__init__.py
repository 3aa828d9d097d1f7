"""Plugin system: hookspecs, spec types and the registry.

Write a plugin as a module with functions decorated by :data:`hookimpl`::

    from sparsetrav.core.plugins import hookimpl, TaskSpec

    @hookimpl
    def register_tasks():
        return [TaskSpec(name="my_task", summary="...", config=MyTaskConfig)]

and name it in your distribution's ``[project.entry-points.sparsetrav]`` table.
"""

from sparsetrav.core.plugins.hookspecs import HOOK_KINDS, hookimpl, hookspec
from sparsetrav.core.plugins.registry import (
    ENTRY_POINT_GROUP,
    DuplicateRegistrationError,
    LoadError,
    PluginError,
    Provider,
    Registration,
    Registry,
    UnknownPluginError,
    get_registry,
    reset_registry,
)
from sparsetrav.core.plugins.specs import (
    SPEC_TYPES,
    ActuatorModelSpec,
    BackendParity,
    EffectSpec,
    EncoderSpec,
    HardwareSpec,
    RobotSpec,
    SensorSpec,
    Spec,
    TaskSpec,
    TerrainSpec,
)
from sparsetrav.core.plugins.task_contract import (
    EpisodeScorer,
    ObsAdapter,
    StudentRecipe,
    TeacherSuccess,
)

__all__ = [
    "ENTRY_POINT_GROUP", "HOOK_KINDS", "SPEC_TYPES", "ActuatorModelSpec", "BackendParity",
    "DuplicateRegistrationError", "EffectSpec", "EncoderSpec", "EpisodeScorer", "HardwareSpec",
    "LoadError", "ObsAdapter", "PluginError", "Provider", "Registration", "Registry",
    "RobotSpec", "SensorSpec", "Spec", "StudentRecipe", "TaskSpec", "TeacherSuccess",
    "TerrainSpec", "UnknownPluginError", "get_registry",
    "hookimpl", "hookspec", "reset_registry",
]
