"""Contact distances of a start placement, as MuJoCo's collision finds them.

A start placed inside a solid (a hook through its bar, a shin through the
other) begins with the contact solver pushing the solids apart rather than
with the robot hanging; a placement is accepted only where every contact's
distance is at least ``-tolerance`` (MuJoCo's contact distance: negative is
penetration depth).
"""

from __future__ import annotations

import mujoco
import torch

#: deepest penetration a placement may have [m] (a seated hook rests on its bar)
PLACEMENT_TOLERANCE_M = 1e-3


def min_contact_distance(env, rows: torch.Tensor) -> torch.Tensor:
    """(n,) the smallest contact distance of env rows ``rows`` in their current state, on
    each row's own model (its ladder variant placed) [m]; +inf where nothing touches."""
    out = torch.full((len(rows),), torch.inf, dtype=torch.float64)
    qpos = env.backend.qpos
    for i, row in enumerate(rows.tolist()):
        model = env.backend.model_of_env(row)
        data = mujoco.MjData(model)
        data.qpos[:] = qpos[row].cpu().numpy()
        mujoco.mj_fwdPosition(model, data)  # kinematics through collision
        if data.ncon:
            out[i] = float(data.contact.dist[:data.ncon].min())
    return out
