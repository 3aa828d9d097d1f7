"""Randomized standing starts the physics can begin from: no limb inside another, soles on
the floor.

The paper's initial joint offsets (±0.2 rad on every joint) applied to a standing
keyframe at its base height leave most starts with a sole 1-4 cm inside the floor
(99 of 128 jump-up starts over 1 cm, 92 of 128 ducking starts) and some
with the two feet or a foot and a shin inside each other (up to 5 cm; 21 and 15 of
128 over 5 mm), so the first substeps are the contact solver pushing solids apart
rather than the robot standing. :func:`settle_standing_start` redraws the joint
offsets of a start whose robot intersects itself (a few tries, then none) and
moves the base height so the lowest robot point is ``floor_clearance`` above the
floor. Base x/y, velocities and the offsets of every other start keep their draws.
"""

from __future__ import annotations

import mujoco
import numpy as np
import torch

from sparsetrav.core.env.randomization import InitialStateRandomization, _uniform


class StandingStartProbe:
    """Kinematic checks of a floating-base robot's starts on a CPU copy of the model.

    ``lowest(qpos)`` (n,) lowest point of the robot's geoms (their bounding boxes) [m],
    ``planar_boxes(qpos)`` each geom's planar box around the base;
    ``self_penetration(qpos)`` (n,) depth of the deepest contact between two of the
    robot's own geoms (0: none) [m], as MuJoCo's collision finds it (only pairs the
    model lets collide).
    """

    def __init__(self, model: mujoco.MjModel, base_body: int) -> None:
        self.model, self.data, self.base = model, mujoco.MjData(model), base_body
        root = model.body_rootid[base_body]
        self.robot = model.body_rootid[model.geom_bodyid] == root
        self.geoms = np.flatnonzero(self.robot)

    def boxes(self, qpos: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """World bounding boxes of the robot's geoms (n, G, 6) as (x_lo, x_hi, y_lo, y_hi,
        z_lo, z_hi) and the base position (n, 3) [m], after a kinematics pass at each
        start's joint angles (from the geoms' own boxes)."""
        out, base = np.zeros((qpos.shape[0], len(self.geoms), 6)), np.zeros((qpos.shape[0], 3))
        aabb = self.model.geom_aabb[self.geoms]
        for i, q in enumerate(qpos.numpy()):
            self.data.qpos[:] = q
            mujoco.mj_kinematics(self.model, self.data)
            rot = self.data.geom_xmat[self.geoms].reshape(-1, 3, 3)
            centre = self.data.geom_xpos[self.geoms] + np.einsum("gij,gj->gi", rot, aabb[:, :3])
            extent = np.einsum("gij,gj->gi", np.abs(rot), aabb[:, 3:])
            out[i, :, 0::2], out[i, :, 1::2] = centre - extent, centre + extent
            base[i] = self.data.xpos[self.base]
        return torch.from_numpy(out), torch.from_numpy(base)

    def lowest(self, qpos: torch.Tensor) -> torch.Tensor:
        return self.boxes(qpos)[0][..., 4].amin(dim=1)

    def planar_boxes(self, qpos: torch.Tensor) -> torch.Tensor:
        """(n, G, 4) (x_lo, x_hi, y_lo, y_hi) of each robot geom relative to the base [m]."""
        boxes, base = self.boxes(qpos)
        return boxes[..., :4] - base[:, None, [0, 0, 1, 1]]

    def self_penetration(self, qpos: torch.Tensor) -> torch.Tensor:
        out = np.zeros(qpos.shape[0])
        for i, q in enumerate(qpos.numpy()):
            self.data.qpos[:] = q
            mujoco.mj_fwdPosition(self.model, self.data)  # kinematics through collision
            con = self.data.contact
            own = self.robot[con.geom1] & self.robot[con.geom2]
            if own.any():
                out[i] = max(0.0, -float(con.dist[own].min()))
        return torch.from_numpy(out)


def settle_standing_start(qpos: torch.Tensor, nominal_joints: torch.Tensor,
                          cfg: InitialStateRandomization, gen: torch.Generator,
                          probe: StandingStartProbe, floor_z: float = 0.0,
                          floor_clearance: float = 0.002, max_penetration: float = 0.002,
                          tries: int = 4) -> dict[str, int]:
    """In place on ``qpos`` (n, 7 + J) whose joints hold randomized offsets from
    ``nominal_joints`` (J,) or (n, J): redraw the offsets of starts whose robot penetrates itself
    by more than ``max_penetration`` (up to ``tries`` times, then the nominal joints),
    then set each base height so the lowest robot point is ``floor_clearance`` above
    ``floor_z``. Returns how many starts were redrawn and how many fell back."""
    redrawn = 0
    nominal = nominal_joints.to(qpos.dtype).expand(qpos.shape[0], -1)
    bad = probe.self_penetration(qpos) > max_penetration
    for _ in range(tries):
        if not bad.any():
            break
        ids = bad.nonzero().flatten()
        redrawn += len(ids)
        offsets = _uniform((len(ids), qpos.shape[1] - 7),
                           (-cfg.joint_position, cfg.joint_position), gen)
        qpos[ids, 7:] = nominal[ids] + offsets
        bad[ids] = probe.self_penetration(qpos[ids]) > max_penetration
    fallback = int(bad.sum())
    qpos[bad, 7:] = nominal[bad]
    qpos[:, 2] += floor_z + floor_clearance - probe.lowest(qpos).to(qpos.dtype)
    return {"redrawn": redrawn, "fallback": fallback}
