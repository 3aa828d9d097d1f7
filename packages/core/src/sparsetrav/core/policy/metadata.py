"""The metadata JSON that travels with an exported policy (``metadata.json`` beside the files).

Everything a deploy loop or the evaluation suite needs to turn raw sensor data
into the policy's inputs and its outputs into joint targets, without importing
the package that trained it:

* joints: ``joint_names`` (all J driven + held joints, in the actuation table's
  order), ``held_joints`` (kept at ``default_pos``), ``action_joints`` (the A
  joints the action vector drives, in action order);
* PD gains ``kp`` [N·m/rad], ``kd`` [N·m·s/rad], ``default_pos`` [rad] and
  ``action_offset`` [rad] (joint targets at zero action), each (J,);
  target = action_offset + action_scale · clip(action, ±action_clip), with
  ``action_scale`` one value per action joint (A,) [rad per unit of action];
  files written before per-joint scales hold one float, read as A copies;
* ``observation``: the groups the policy reads and their per-env shapes, the
  order of the 1D input (``input_order``), the proprio frame's fields
  (``proprio_frame``, ``history`` frames oldest first) and the command fields;
* ``lidar``: sensor name, grid (A, E) × channels (x, y, z, range) in the sensor
  frame, range gate [m], invalid value, refresh rate [Hz];
* ``recurrent``: GRU hidden size and layers (state (layers, B, hidden));
* ``io``: names of the ONNX inputs/outputs; ``files``: the exported files.

:func:`check_compatible` compares a metadata object with an env and refuses a
mismatch (joint order, action joints, control rate, observation shapes) with
a message naming the field and the fix.
"""

from __future__ import annotations

import dataclasses
import json
import pathlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

FORMAT_VERSION = 1
METADATA_FILE = "metadata.json"


class MetadataError(ValueError):
    """An exported policy's metadata is missing, malformed or does not fit the env."""


def per_joint_scale(scale: float | Sequence[float], joints: int) -> tuple[float, ...]:
    """A stored action scale as one float per joint: files written before per-joint
    scales hold one float for all (broadcast); a sequence is kept as is (its length is
    the caller's to check, with the caller's field name in the error)."""
    if isinstance(scale, int | float):
        return (float(scale),) * joints
    return tuple(float(v) for v in scale)


@dataclass(frozen=True)
class PolicyMetadata:
    """See the module docstring; lists are plain JSON types (floats, strings)."""

    joint_names: tuple[str, ...]
    held_joints: tuple[str, ...]
    action_joints: tuple[str, ...]
    kp: tuple[float, ...]
    kd: tuple[float, ...]
    default_pos: tuple[float, ...]
    action_offset: tuple[float, ...]
    action_scale: tuple[float, ...]
    action_clip: float
    control_rate_hz: float
    observation: dict[str, Any]
    lidar: dict[str, Any] | None
    recurrent: dict[str, Any]
    io: dict[str, Any] = field(default_factory=lambda: {
        "inputs": ["obs", "lidar", "h_in"], "outputs": ["actions", "h_out"]})
    files: dict[str, str] = field(default_factory=dict)
    task: str = ""
    robot: str = ""
    policy: str = ""
    format_version: int = FORMAT_VERSION

    def __post_init__(self) -> None:
        j = len(self.joint_names)
        for name in ("kp", "kd", "default_pos", "action_offset"):
            if len(getattr(self, name)) != j:
                raise MetadataError(f"metadata.{name} has {len(getattr(self, name))} entries "
                                    f"but joint_names has {j}; write one value per joint")
        object.__setattr__(self, "action_scale",
                           per_joint_scale(self.action_scale, len(self.action_joints)))
        if len(self.action_scale) != len(self.action_joints):
            raise MetadataError(f"metadata.action_scale has {len(self.action_scale)} entries but "
                                f"action_joints has {len(self.action_joints)}; write one per "
                                "action joint (or one float for all)")
        unknown = [n for n in (*self.held_joints, *self.action_joints)
                   if n not in self.joint_names]
        if unknown:
            raise MetadataError(f"metadata: joints {unknown} are not in joint_names")

    # -- derived --------------------------------------------------------------------
    @property
    def num_actions(self) -> int:
        return len(self.action_joints)

    @property
    def obs_dim(self) -> int:
        """Width of the 1D input (the groups of ``observation['input_order']``)."""
        shapes = self.observation["groups"]
        return sum(int(shapes[g][0]) for g in self.observation["input_order"])

    # -- JSON -----------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        return {f.name: _plain(getattr(self, f.name)) for f in dataclasses.fields(self)}

    def write(self, folder: pathlib.Path | str) -> pathlib.Path:
        path = pathlib.Path(folder) / METADATA_FILE
        path.write_text(json.dumps(self.to_dict(), indent=2) + "\n")
        return path

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> PolicyMetadata:
        version = data.get("format_version")
        if version != FORMAT_VERSION:
            raise MetadataError(f"metadata.format_version={version!r}, this reader knows "
                                f"{FORMAT_VERSION}; re-export the policy with this version")
        names = {f.name for f in dataclasses.fields(cls)}
        missing = sorted(f.name for f in dataclasses.fields(cls)
                         if f.name not in data and f.default is dataclasses.MISSING
                         and f.default_factory is dataclasses.MISSING)
        if missing:
            raise MetadataError(f"metadata lacks fields {missing}; re-export the policy")
        kwargs = {k: v for k, v in data.items() if k in names}
        for k in ("joint_names", "held_joints", "action_joints", "kp", "kd", "default_pos",
                  "action_offset"):
            kwargs[k] = tuple(kwargs[k])
        return cls(**kwargs)

    @classmethod
    def read(cls, folder: pathlib.Path | str) -> PolicyMetadata:
        path = pathlib.Path(folder)
        path = path / METADATA_FILE if path.is_dir() else path
        if not path.is_file():
            raise MetadataError(f"no {METADATA_FILE} at {path}; an exported policy folder "
                                "holds metadata.json beside the ONNX/TorchScript files")
        try:
            return cls.from_dict(json.loads(path.read_text()))
        except json.JSONDecodeError as exc:
            raise MetadataError(f"{path}: not valid JSON ({exc})") from exc


def _plain(value: Any) -> Any:
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


# -- from an env --------------------------------------------------------------------------

PROPRIO_FIELDS = ("joint_pos_rel_default", "joint_vel", "gyro", "projected_gravity",
                  "last_action")
"""Order inside one proprio frame (``sparsetrav.core.env.proprio.proprio_frame``)."""


def observation_layout(env, input_order: tuple[str, ...] = ("proprio", "command"),
                       lidar_group: str | None = "lidar") -> dict[str, Any]:
    """The observation block of the metadata, read from ``env``'s current observations."""
    obs = env.get_observations()
    groups = [*input_order, *([lidar_group] if lidar_group else [])]
    have = set(obs.keys())  # a TensorDict does not support ``in`` directly
    missing = [g for g in groups if g not in have]
    if missing:
        raise MetadataError(f"the env has no observation groups {missing}; it gives "
                            f"{sorted(obs.keys())}")
    a = len(env.ids.action_joints)
    history = env.task.config.history_length
    sizes = {"joint_pos_rel_default": a, "joint_vel": a, "gyro": 3, "projected_gravity": 3,
             "last_action": a}
    command_fields = getattr(env.task, "command_fields", None)
    if command_fields is None:
        width = int(obs["command"].shape[-1])
        # The ladder tasks' 3-vector; other tasks name their own via ``command_fields``.
        command_fields = ({"goal_x": 1, "goal_y": 1, "trigger": 1} if width == 3
                          else {"goal_x": 1, "goal_y": 1} if width == 2 else {"command": width})
    return {
        "groups": {g: list(obs[g].shape[1:]) for g in groups},
        "input_order": list(input_order),
        "lidar_group": lidar_group,
        "proprio_frame": [{"name": n, "size": sizes[n]} for n in PROPRIO_FIELDS],
        "proprio_units": "rad, rad/s, rad/s (base frame), unit vector (base frame), raw action",
        "history": history,
        "history_order": "oldest_first",
        "command": [{"name": k, "size": v} for k, v in command_fields.items()],
        "command_units": "goal relative to the base in its yaw frame [m]; trigger 0/1",
    }


def lidar_block(env, group: str = "lidar") -> dict[str, Any] | None:
    """Lidar config of the env's sensor (duck-typed: core never imports the sensor's package)."""
    sensor = env.sensors.get(group)
    if sensor is None:
        return None
    scan = sensor.config.scan
    shape = list(sensor.frame.data.shape[1:])
    return {
        "sensor": env.task.config.lidar_sensor,
        "model": getattr(sensor.config, "model", None),
        "grid_shape": shape[:2],
        "channels": ["x", "y", "z", "range"],
        "frame": f"sensor site {sensor.config.site!r} (x boresight, y left, z up)",
        "grid_order": "(azimuth, elevation)",
        "range_gate": list(scan.range_gate),
        "invalid_value": float(scan.invalid_value),
        "refresh_hz": float(scan.refresh_rate),
    }


def metadata_from_env(env, recurrent: dict[str, Any], *, policy: str = "",
                      files: dict[str, str] | None = None,
                      input_order: tuple[str, ...] = ("proprio", "command"),
                      lidar_group: str | None = "lidar") -> PolicyMetadata:
    """Metadata of a policy trained on ``env`` (a :class:`SparsetravEnv`).

    ``recurrent``: ``{"type": "gru", "hidden_size": H, "num_layers": L}``.
    """
    from sparsetrav.core.env.vec_env import ACTION_CLIP

    joints = env.pipeline.joints
    names = tuple(joints.names)

    def floats(t) -> tuple[float, ...]:
        return tuple(float(x) for x in t.flatten().tolist())

    return PolicyMetadata(
        joint_names=names,
        held_joints=tuple(env.robot.held_joints),
        action_joints=tuple(names[i] for i in env.ids.action_joints.tolist()),
        kp=floats(joints.kp), kd=floats(joints.kd), default_pos=floats(joints.default_pos),
        action_offset=floats(env.action_offset),
        action_scale=floats(env.action_scale), action_clip=float(ACTION_CLIP),
        control_rate_hz=1.0 / env.dt,
        observation=observation_layout(env, input_order, lidar_group),
        lidar=lidar_block(env, lidar_group) if lidar_group else None,
        recurrent=dict(recurrent), files=dict(files or {}),
        task=env.task.name, robot=env.task.config.robot, policy=policy)


def check_compatible(meta: PolicyMetadata, env) -> None:
    """Refuse to run ``meta``'s policy on ``env`` if their interfaces differ.

    Checked: joint order, action joints, action offset and scale, control rate,
    the observation groups' shapes and (if both have one) the lidar grid. PD gains
    are not checked: a validation profile may randomize them on purpose.
    """
    other = metadata_from_env(env, meta.recurrent, input_order=tuple(
        meta.observation["input_order"]), lidar_group=meta.observation.get("lidar_group"))
    fix = "export the policy from an env of the same robot and task, or evaluate it on one"
    check_joint_order(meta, other.joint_names, owner="the env", fix=fix)
    if meta.action_joints != other.action_joints:
        raise MetadataError(f"metadata.action_joints {list(meta.action_joints)} differ from the "
                            f"env's {list(other.action_joints)}. {fix}")
    if abs(meta.control_rate_hz - other.control_rate_hz) > 1e-6:
        raise MetadataError(f"metadata.control_rate_hz={meta.control_rate_hz} but the env runs "
                            f"at {other.control_rate_hz} Hz; keep sim.dt * sim.substeps equal "
                            "to the training control period")
    if max(abs(a - b) for a, b in zip(meta.action_scale, other.action_scale, strict=True)) > 1e-9:
        raise MetadataError(f"metadata.action_scale={list(meta.action_scale)} but the env's task "
                            f"uses {list(other.action_scale)}; set task.action_scale and "
                            "task.joint_action_scale as the policy was trained")
    err = max((abs(a - b) for a, b in zip(meta.action_offset, other.action_offset, strict=True)),
              default=0.0)
    if err > 1e-4:
        raise MetadataError(f"metadata.action_offset differs from the env's by up to {err:.3g} "
                            f"rad; the env's task sets another nominal pose. {fix}")
    want, got = meta.observation["groups"], other.observation["groups"]
    for group, shape in want.items():
        if list(got.get(group, [])) != list(shape):
            raise MetadataError(f"metadata.observation.groups[{group!r}]={shape} but the env "
                                f"gives {got.get(group)}. {fix}")


def check_joint_order(meta: PolicyMetadata, names: tuple[str, ...], *, owner: str,
                      fix: str) -> None:
    """Refuse ``meta`` if its ``joint_names`` are not exactly ``names`` (the order of
    ``owner``: an env, a robot config, a robot), naming the first differing index."""
    if tuple(meta.joint_names) == tuple(names):
        return
    pairs = zip(meta.joint_names, names, strict=False)
    first = next((i for i, (a, b) in enumerate(pairs) if a != b),
                 min(len(meta.joint_names), len(names)))
    raise MetadataError(
        f"metadata.joint_names differs from {owner}'s joint order at index {first} "
        f"({_at(meta.joint_names, first)!r} vs {owner}'s {_at(names, first)!r}); "
        f"actions would drive the wrong joints. {fix}")


def _at(seq, i):
    return seq[i] if i < len(seq) else "<none>"
