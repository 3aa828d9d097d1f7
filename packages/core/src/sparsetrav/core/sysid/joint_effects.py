"""Per-joint copies of the library's actuation and dynamics effects (one drive's error).

A real robot's errors are per drive: one knee's torque constant, one elbow's
friction. For every library effect that declares how it acts on one joint,
:func:`per_joint_effects` makes one effect per joint, named
``<effect>@<joint>`` (``torque_scale@J03_KNEE_PITCH_L``), with the parent's
parameters, neutral values and bounds:

* ``extra["per_joint"]`` = {param: (pipeline section, per-env field, "mul" | "add")}:
  the value multiplies (scales) or adds to (offsets) that joint's column of the
  actuation pipeline's ``(N, J)`` per-env parameter, on top of the scalar
  effects. The channels replay them (:func:`joint_terms`). They are replay-only:
  the actuation params dataclasses hold one value for all joints, so a model
  extension cannot carry them to ``train`` (listed under ``replay_only`` in
  ``fitted.yaml``).
* ``extra["per_joint_model"]``: the parent's ``apply_model`` restricted to the
  joint's own dof (MuJoCo fields are per dof), so the extension applies it.

The finder chooses between the scalar effect and per-joint ones by the same
held-out test (:mod:`.finder`); per-joint candidates are screened to the joints
that hold most of the current residual (:func:`screened_joints`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from sparsetrav.core.sysid.effect import Effect

SEP = "@"


def _model_on_joint(parent: Effect, joint: str):
    def apply(model, values, dof_ids) -> None:
        parent.apply_model(model, values, [int(model.jnt_dofadr[model.joint(joint).id])])
    return apply


def per_joint_effect(parent: Effect, joint: str, index: int) -> Effect:
    """``parent`` acting on ``joint`` (position ``index`` in the robot's joint order) alone."""
    model = _model_on_joint(parent, joint) if parent.extra.get("per_joint_model") else None
    return Effect(f"{parent.name}{SEP}{joint}", parent.channel,
                  f"{parent.summary} — {joint} only", parent.params, apply_model=model,
                  extra={**{k: v for k, v in parent.extra.items() if k != "channel"},
                         "parent": parent.name, "joint": joint, "joint_index": index})


def per_joint_effects(library: Mapping[str, Effect], joint_names: Sequence[str]
                      ) -> dict[str, Effect]:
    """The per-joint effects of ``library`` for a robot with ``joint_names``, by name."""
    out = {}
    for parent in library.values():
        if "per_joint" in parent.extra or parent.extra.get("per_joint_model"):
            for j, joint in enumerate(joint_names):
                e = per_joint_effect(parent, joint, j)
                out[e.name] = e
    return out


def parent_name(name: str) -> str:
    """The library effect a (maybe per-joint) effect name belongs to."""
    return name.split(SEP, 1)[0]


def joint_of(name: str) -> str | None:
    return name.split(SEP, 1)[1] if SEP in name else None


def joint_terms(effects: Mapping[str, Effect], values: Mapping[str, Mapping[str, float]]
                ) -> list[tuple[str, str, str, int, float]]:
    """(section, field, "mul" | "add", joint index, value) of the per-joint actuation
    effects in ``values`` that depart from neutral."""
    out = []
    for name, params in values.items():
        effect = effects.get(name)
        if effect is None or "joint_index" not in effect.extra or "per_joint" not in effect.extra:
            continue
        checked = effect.check(params)
        for p in effect.params:
            section, field, combine = effect.extra["per_joint"][p.name]
            if checked[p.name] != p.neutral:
                out.append((section, field, combine, int(effect.extra["joint_index"]),
                            float(checked[p.name])))
    return out


def screened_joints(residual: np.ndarray, joint: np.ndarray, num_joints: int, top: int
                    ) -> set[int]:
    """The ``top`` joints holding most of ``residual``'s sum of squares (rows ``joint``;
    rows ``j + num_joints`` are joint j's too, e.g. the dynamics channel's q̇ rows)."""
    rows = joint >= 0
    sse = np.bincount(joint[rows] % num_joints, weights=residual[rows] ** 2,
                      minlength=num_joints)
    return set(np.argsort(sse)[::-1][:top].tolist())
