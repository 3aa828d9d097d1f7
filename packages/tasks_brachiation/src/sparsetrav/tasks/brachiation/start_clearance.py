"""Standing starts clear of the ladder's posts.

The paper's ±0.5 m initial base spread around a start 0.35 m behind the first
bar overlaps the two posts that carry the rails to the floor (0.3 m before the
first bar, just outside the bar ends): at level 1 a fifth of the jump-up starts
had the robot inside a post, up to 8 cm deep (27 of 128 envs, 2026-12-14), so
those episodes began with MuJoCo pushing the robot out of a solid. Such a start
is moved sideways, between the posts, until every robot geom beside a post
clears it by ``margin``; where the robot is wider than the gap (a wide stance on
a 0.7 m ladder), it moves along x to the nearer side of the posts instead. Every
other start keeps its draw. The rails above are out of reach: the standing robot
is 1.39 m tall, the lowest rail 1.57 m (first bar at 1.6 m, 5° tilt).
"""

from __future__ import annotations

import mujoco
import numpy as np
import torch


class GeomBoxes:
    """Each robot geom's planar bounding box relative to the base, per start.

    ``boxes(qpos)`` -> (n, G, 4) as (x_lo, x_hi, y_lo, y_hi) [m] for the G geoms of
    the bodies under the base's root, after a kinematics pass at each start's own
    joint angles (the joint-offset draws swing arms and legs by up to 0.2 rad).
    """

    def __init__(self, model: mujoco.MjModel, base_body: int) -> None:
        self.model, self.base = model, base_body
        self.data = mujoco.MjData(model)
        root = model.body_rootid[base_body]
        self.geoms = np.flatnonzero(model.body_rootid[model.geom_bodyid] == root)

    def __call__(self, qpos: torch.Tensor) -> torch.Tensor:
        out = np.zeros((qpos.shape[0], len(self.geoms), 4))
        aabb = self.model.geom_aabb[self.geoms]
        for i, q in enumerate(qpos.numpy()):
            self.data.qpos[:] = q
            mujoco.mj_kinematics(self.model, self.data)
            rot = self.data.geom_xmat[self.geoms].reshape(-1, 3, 3)
            centre = self.data.geom_xpos[self.geoms] + np.einsum("gij,gj->gi", rot, aabb[:, :3])
            extent = np.einsum("gij,gj->gi", np.abs(rot), aabb[:, 3:])
            rel = centre[:, :2] - self.data.xpos[self.base, :2]
            out[i] = np.stack([rel[:, 0] - extent[:, 0], rel[:, 0] + extent[:, 0],
                               rel[:, 1] - extent[:, 1], rel[:, 1] + extent[:, 1]], axis=1)
        return torch.from_numpy(out)


def clear_of_posts(xy: torch.Tensor, posts: torch.Tensor, post_half: float,
                   boxes: torch.Tensor, margin: float) -> torch.Tensor:
    """Base positions ``xy`` (n, 2) moved so every geom box (n, G, 4) (relative to the
    base) clears the two start posts ``posts`` (n, 2, 2) (left, right; square, half
    side ``post_half``, one x) by ``margin``: in y to between the posts, or, where no
    y fits, in x to the nearer side of them. Returns a new tensor."""
    out = xy.clone()
    x_lo, x_hi, y_lo, y_hi = boxes.unbind(-1)
    px, left, right = posts[:, 0, 0, None], posts[:, 0, 1], posts[:, 1, 1]
    keep = post_half + margin
    beside = (out[:, 0, None] + x_lo < px + keep) & (out[:, 0, None] + x_hi > px - keep)
    inf = torch.full_like(y_hi, torch.inf)
    # Base y for which the geoms beside the posts stay inside them (by ``keep``).
    hi = left - keep - torch.where(beside, y_hi, -inf).amax(dim=1)
    lo = right + keep - torch.where(beside, y_lo, inf).amin(dim=1)
    y = out[:, 1]
    inside = (y >= lo) & (y <= hi)
    # A start wholly outside the ladder (every geom beyond a post) is clear too.
    outside = (y + torch.where(beside, y_lo, inf).amin(dim=1) > left + keep) | \
              (y + torch.where(beside, y_hi, -inf).amax(dim=1) < right - keep)
    hits = ~inside & ~outside
    fits = lo <= hi
    out[:, 1] = torch.where(hits & fits, torch.minimum(torch.maximum(y, lo), hi), y)
    ahead = px[:, 0] + keep - x_lo.amin(dim=1)  # the whole robot past the posts
    behind = px[:, 0] - keep - x_hi.amax(dim=1)  # the whole robot before them
    x = out[:, 0]
    nearer = torch.where(ahead - x < x - behind, ahead, behind)
    out[:, 0] = torch.where(hits & ~fits, nearer, x)
    return out
