"""What a plugin hands to the registry: one small frozen dataclass per kind.

Every spec carries a stable ``name`` (the key users type on the command line), a
one-line ``summary``, an optional ``config`` dataclass type whose defaults are
the paper's numbers, and an optional ``factory`` that builds the live object
from such a config. Kind-specific fields are added by subclassing as the
capabilities land; the registry only relies on the fields defined here.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

from sparsetrav.core.plugins.task_contract import StudentRecipe, TeacherSuccess

if TYPE_CHECKING:
    from sparsetrav.core.evaluate.parts import SuitePart


@dataclass(frozen=True)
class Spec:
    """Base of every registered item."""

    KIND: ClassVar[str] = ""

    name: str
    summary: str
    config: type | None = None
    factory: Callable[..., Any] | None = None

    def __post_init__(self) -> None:
        if not self.name or not self.name.replace("_", "").replace("-", "").isalnum():
            raise ValueError(
                f"{type(self).__name__}.name={self.name!r}: use a non-empty identifier "
                "of letters, digits, '_' or '-' (it is typed on the command line)"
            )
        if self.config is not None and not dataclasses.is_dataclass(self.config):
            raise TypeError(
                f"{type(self).__name__}({self.name!r}).config must be a dataclass type, "
                f"got {self.config!r}"
            )

    def default_config(self) -> Any:
        """A fresh instance of the spec's config dataclass, or ``None``."""
        return None if self.config is None else self.config()

    def build(self, config: Any = None) -> Any:
        """Build the live object (``factory(config)``), with defaults if no config."""
        if self.factory is None:
            raise TypeError(f"{self.KIND} {self.name!r} has no factory to build from")
        if config is None:
            config = self.default_config()
        return self.factory(config) if config is not None else self.factory()


@dataclass(frozen=True)
class RobotSpec(Spec):
    """A robot: MJCF builder, joint table, actuator classes, sensor mounts.

    ``factory(config)`` returns the robot alone as a ``mujoco.MjSpec``;
    ``build_scene(name, **params)`` returns a built-in scene (robot + world) with
    a keyframe named in ``scene_keyframes[name]`` that the robot can hold under PD.
    ``joint_table(device=, dtype=)`` gives the
    :class:`sparsetrav.core.actuation.JointActuatorTable` in ``joint_names`` order and
    ``actuation()`` the robot's :class:`sparsetrav.core.actuation.ActuationConfig`.
    ``export_artifacts(out_dir)`` writes fabrication files (e.g. hook plates) and
    returns ``{label: path}``. ``contact_sensors`` maps limbs ("hand_l", "foot_r", ...)
    to contact sensors whose data is [count, fx, fy, fz]; ``hold_gains`` names the
    gain profile for holding a scene's keyframe with no policy in the loop.
    """

    KIND: ClassVar[str] = "robot"

    joint_names: tuple[str, ...] = ()
    scene_keyframes: Mapping[str, str] = field(default_factory=dict)
    build_scene: Callable[..., Any] | None = None
    joint_table: Callable[..., Any] | None = None
    actuation: Callable[[], Any] | None = None
    export_artifacts: Callable[[Any], dict[str, Any]] | None = None
    lidar_site: str | None = None  # site at the lidar's sensor frame
    imu_site: str | None = None
    contact_sensors: Mapping[str, str] = field(default_factory=dict)  # limb -> sensor name
    hold_gains: str | None = None  # joint_table(gains=...) profile that holds a pose unaided
    held_joints: tuple[str, ...] = ()  # joints held at their default, not driven by actions
    torso_body: str | None = None  # body that gets torso disturbances and the torso mass DR
    hand_bodies: tuple[str, ...] = ()  # bodies whose contacts are wanted (hooks, hands)
    foot_bodies: tuple[str, ...] = ()
    limbs: Mapping[str, tuple[str, ...]] = field(default_factory=dict)  # limb -> joint names
    arm_joints: tuple[str, ...] = ()  # joints whose thermal state the reward watches

    @property
    def scenes(self) -> tuple[str, ...]:
        return tuple(self.scene_keyframes)


@dataclass(frozen=True)
class SensorSpec(Spec):
    """A sensor: rate, output shape, noise models."""

    KIND: ClassVar[str] = "sensor"


@dataclass(frozen=True)
class ActuatorModelSpec(Spec):
    """An actuator-limit model (DC-motor envelope, battery sag, thermal, ...).

    ``factory(params, num_envs=, joints=, dt=, device=, dtype=)`` builds the model
    from an instance of ``config`` (a frozen dataclass with an ``enabled`` field).
    Core registers the pipeline's built-in stages; any other name is a
    :class:`sparsetrav.core.actuation.TorqueLimitModel`, added by
    ``env.actuator_models`` / ``--actuator-model`` (see
    :mod:`sparsetrav.core.actuation.torque_limit`).
    """

    KIND: ClassVar[str] = "actuator_model"


@dataclass(frozen=True)
class EncoderSpec(Spec):
    """A perception encoder for the student policy, chosen by distill's ``encoder``.

    ``factory(config)`` returns an ``nn.Module`` with an int ``feature_dim`` (F) and a
    bool ``uses_proprio``; ``forward(grid (B, A, E, 4), proprio (B, P))`` gives
    ``(B, F)``. The student fills the config's ``grid_shape`` and ``proprio_dim``
    fields where it has them.
    """

    KIND: ClassVar[str] = "encoder"


@dataclass(frozen=True)
class BackendParity:
    """How closely the task on the MuJoCo Warp backend must follow the CPU backend.

    The warp-CPU parity test and the GPU check step the task on both backends from
    the same state with the same actions; every ``window`` control steps the warp
    state is set to the CPU one, and within a window max |qpos_cpu - qpos_warp|
    must stay under ``max_dqpos`` [m or rad]. ``overrides`` (``task.<key>=value``)
    choose the terrain the comparison runs on. The numbers are the task's own: a
    task whose stance hinges on contact events needs a window of 1; one whose
    contacts differ by manifold between the engines needs a looser bound.
    """

    window: int
    max_dqpos: float
    overrides: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.window < 1:
            raise ValueError(f"BackendParity.window={self.window}: use 1 or more control steps")
        if not self.max_dqpos > 0:
            raise ValueError(f"BackendParity.max_dqpos={self.max_dqpos}: use a positive bound")


@dataclass(frozen=True)
class TaskSpec(Spec):
    """A task: scene builder, observations, rewards, terminations, commands, curriculum.

    ``backend_parity``: the task's bound against the CPU backend on the warp backend
    (``None``: the task is not compared, and the GPU check refuses it by name).
    ``success``: what a success of the task's first episode is (the levels suite and
    the teacher scoring; ``None``: they refuse the task by name). ``student``: how the
    task is distilled from teachers (``None``: it is not a student task).
    ``suite_part``: the sim-to-sim table the task is evaluated in
    (:class:`~sparsetrav.core.evaluate.parts.SuitePart`; ``None``: none).
    See :mod:`sparsetrav.core.plugins.task_contract`.
    """

    KIND: ClassVar[str] = "task"

    backend_parity: BackendParity | None = None
    success: TeacherSuccess | None = None
    student: StudentRecipe | None = None
    suite_part: SuitePart | None = None


@dataclass(frozen=True)
class TerrainSpec(Spec):
    """A procedural world (ladder, overhead bars, ...) that tasks place the robot in.

    ``factory(config)`` returns a terrain generator: an object with
    ``build(scene: sparsetrav.core.scene.SceneBuilder, rng: numpy.random.Generator)``
    that adds static geometry to the scene and returns what the task needs to
    know about it (e.g. bar endpoints for the privileged observation).
    """

    KIND: ClassVar[str] = "terrain"


@dataclass(frozen=True)
class EffectSpec(Spec):
    """A model extension the sysid gap finder may propose and fit."""

    KIND: ClassVar[str] = "effect"


@dataclass(frozen=True)
class HardwareSpec(Spec):
    """A deploy backend or transport."""

    KIND: ClassVar[str] = "hardware"


SPEC_TYPES: dict[str, type[Spec]] = {
    cls.KIND: cls
    for cls in (
        RobotSpec,
        SensorSpec,
        ActuatorModelSpec,
        EncoderSpec,
        TaskSpec,
        TerrainSpec,
        EffectSpec,
        HardwareSpec,
    )
}
