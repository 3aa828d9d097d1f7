"""Model-extension files: the accepted effects and their parameters, applied to the simulator.

Format (YAML)::

    sparsetrav_model_extension: 1
    source: path/of/the/log          # informational
    effects:
      - name: torque_scale
        params: {scale: 1.048}

Every effect must be in the library (or a per-joint MuJoCo-side effect,
``joint_friction@J03_KNEE_PITCH_L``) and every value within its bounds; the
loader names the offender and the valid choices. ``replay_only`` lists the
per-joint actuation values (``torque_scale@J03_KNEE_PITCH_L``) the finder named,
which the actuation params (one value for all joints) cannot carry; the loader
ignores it. Applying an extension writes the same params the simulator runs
(actuation params dataclasses, MuJoCo dof fields, lidar noise configs), so
``train`` / ``evaluate`` / ``render`` use it as is.
"""

from __future__ import annotations

import pathlib
from dataclasses import dataclass

import yaml

from sparsetrav.core.sysid.effect import Effect
from sparsetrav.core.sysid.joint_effects import joint_of, parent_name, per_joint_effect
from sparsetrav.core.sysid.library import load_library

FORMAT_VERSION = 1


def replay_only(effect: Effect) -> bool:
    """A per-joint actuation effect or a sub-step delay: the channels replay it, the
    actuation params cannot carry it to ``train``."""
    return (("joint_index" in effect.extra and "per_joint" in effect.extra)
            or bool(effect.extra.get("replay_only")))


class ExtensionError(ValueError):
    """A model-extension file that cannot be applied; the message says why and the fix."""


@dataclass(frozen=True)
class ModelExtension:
    """Attributes: effects: ((Effect, values), ...) in the order they were accepted."""

    effects: tuple[tuple[Effect, dict[str, float]], ...] = ()
    replay_only: tuple[tuple[Effect, dict[str, float]], ...] = ()

    def apply_actuation(self, config):
        """An ``ActuationConfig`` with the actuation effects applied."""
        for effect, values in self.effects:
            if effect.apply_actuation is not None:
                config = effect.apply_actuation(config, values)
        return config

    def apply_model(self, model, joint_names) -> None:
        """Apply the MuJoCo-side effects to ``model`` (in place) for the named joints."""
        dof_ids = [int(model.jnt_dofadr[model.joint(n).id]) for n in joint_names]
        for effect, values in self.effects:
            if effect.apply_model is not None:
                effect.apply_model(model, values, dof_ids)

    def apply_lidar(self, config):
        """A lidar noise config with the lidar effects applied."""
        for effect, values in self.effects:
            if effect.apply_lidar is not None:
                config = effect.apply_lidar(config, values)
        return config

    def to_yaml(self, source: str = "") -> str:
        return yaml.safe_dump({
            "sparsetrav_model_extension": FORMAT_VERSION, "source": source,
            "effects": [{"name": e.name, "params": dict(v)} for e, v in self.effects],
            **({"replay_only": [{"name": e.name, "params": dict(v)}
                                for e, v in self.replay_only]} if self.replay_only else {})},
            sort_keys=False)


def load_extension(path: str | pathlib.Path | None, registry=None) -> ModelExtension:
    """Read and validate a model-extension file (``None`` or ``""``: the empty extension)."""
    if not path:
        return ModelExtension()
    path = pathlib.Path(path)
    if not path.is_file():
        raise ExtensionError(f"--model-extension {path}: no such file (write one with "
                             "`sparsetrav sysid LOG --out DIR`: DIR/fitted.yaml)")
    data = yaml.safe_load(path.read_text()) or {}
    if not isinstance(data, dict) or data.get("sparsetrav_model_extension") != FORMAT_VERSION:
        raise ExtensionError(f"{path}: not a model extension (expected the key "
                             f"'sparsetrav_model_extension: {FORMAT_VERSION}')")
    library = load_library(registry)
    out = []
    for i, item in enumerate(data.get("effects") or []):
        name = item.get("name") if isinstance(item, dict) else None
        if isinstance(name, str) and parent_name(name) in library and name not in library:
            parent = library[parent_name(name)]
            if not parent.extra.get("per_joint_model"):
                raise ExtensionError(
                    f"{path}: effects[{i}].name={name!r} is a per-joint actuation value, which "
                    "the actuation params cannot hold (one value for all joints); move it to "
                    "'replay_only' or use the scalar effect " + repr(parent.name))
            library = {**library, name: per_joint_effect(parent, joint_of(name), -1)}
        if name not in library:
            raise ExtensionError(f"{path}: effects[{i}].name={name!r} is not in the effect "
                                 f"library; valid names: {sorted(library)}")
        try:
            values = library[name].check(item.get("params") or {})
        except ValueError as err:
            raise ExtensionError(f"{path}: effects[{i}]: {err}") from None
        out.append((library[name], values))
    return ModelExtension(tuple(out))
