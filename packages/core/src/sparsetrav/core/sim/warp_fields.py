"""Which mujoco_warp model and data fields the Warp backend batches, copies or emulates.

mujoco_warp keeps one copy of most model arrays and indexes them per world as
``field[worldid % field.shape[0]]``: a field whose leading dimension is ``"*"``
in ``mujoco_warp.Model`` may be given one row per world (``nworld``) and every
kernel then reads that world's row. That is how domain randomization and
terrain variants work here: the backend replaces a field's array by a
``(nworld, ...)`` tile of it on first use.
"""

from __future__ import annotations

import copy
import dataclasses
from typing import Any

import mujoco
import numpy as np
import torch

# Fields that ``mujoco_warp.set_const`` writes from the fields a user edits. They
# are batched together with the first edited field: a shared (1, ...) output row
# would be written by every world's thread at once and hold an arbitrary world's
# values.
SET_CONST_OUTPUTS = ("body_subtreemass", "body_invweight0", "dof_invweight0", "geom_aabb",
                     "geom_rbound", "actuator_acc0", "tendon_invweight0", "tendon_length0",
                     "cam_pos0", "cam_mat0", "cam_poscom0", "light_pos0", "light_dir0",
                     "light_poscom0", "eq_data")

# Per-world geom visibility used to emulate a per-env ``geom_group`` for rays:
# mujoco_warp's ``geom_group`` is shared by all worlds, but its ray kernels skip a
# geom whose (per-world) material id is -1 and rgba alpha is 0.
RAY_MASK_FIELDS = ("geom_rgba", "geom_matid")

# Per-env fields the backend keeps itself because mujoco_warp shares them.
EMULATED_FIELDS = ("geom_group",)

# Data arrays a step starts from (with mjSTATE_INTEGRATION's meaning); copied by
# state_dict. ``history``/``plastic``/``userdata`` are often empty and then skipped.
STATE_FIELDS = ("time", "qpos", "qvel", "act", "qacc_warmstart", "ctrl", "qfrc_applied",
                "xfrc_applied", "mocap_pos", "mocap_quat", "eq_active", "userdata",
                "plastic", "history")

# Data arrays whose MuJoCo layout is row-major 3x3 flattened to 9 numbers; warp
# stores them as mat33, so their torch views are reshaped (a view, no copy).
MAT33_OUTPUTS = ("xmat", "ximat", "geom_xmat", "site_xmat", "cam_xmat")


def batchable_model_fields(model_type: type) -> frozenset[str]:
    """Names of ``mujoco_warp.Model`` array fields whose leading dimension is per world."""
    names = set()
    for f in dataclasses.fields(model_type):
        shape = getattr(f.type, "shape", None)
        if shape and shape[0] == "*":
            names.add(f.name)
    return frozenset(names)


def tile_per_world(wp: Any, array: Any, nworld: int) -> Any:
    """A ``(nworld, ...)`` warp array holding ``nworld`` copies of row 0 of ``array``."""
    if array.shape[0] == nworld:
        return array
    host = array.numpy()[:1]
    reps = (nworld,) + (1,) * (host.ndim - 1)
    return wp.array(np.tile(host, reps), dtype=array.dtype, device=array.device)


def static_geom_frames(model: mujoco.MjModel, device: torch.device):
    """(geom ids (G,), body positions (G, 3), body rotations (G, 3, 3)) of the geoms
    mujoco_warp treats as static: welded to the world, not under a mocap body."""
    body = model.geom_bodyid
    static = (model.body_weldid[body] == 0) & (model.body_mocapid[model.body_rootid[body]] == -1)
    ids = np.flatnonzero(static)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    pos = torch.as_tensor(data.xpos[body[ids]], dtype=torch.float32, device=device)
    mat = torch.as_tensor(data.xmat[body[ids]].reshape(-1, 3, 3), dtype=torch.float32,
                          device=device)
    return torch.as_tensor(ids, dtype=torch.long, device=device), pos, mat


def quat_to_mat(q: torch.Tensor) -> torch.Tensor:
    """(..., 4) unit quaternions (w, x, y, z) -> (..., 3, 3) rotation matrices."""
    w, x, y, z = q.unbind(-1)
    rows = (1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y))
    return torch.stack(rows, dim=-1).reshape(*q.shape[:-1], 3, 3)


def copy_model(model: mujoco.MjModel) -> mujoco.MjModel:
    return copy.deepcopy(model)
