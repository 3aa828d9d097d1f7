"""Standing starts clear of the ladder's posts.

The paper's ±0.5 m initial base spread around a start 0.35 m behind the first
bar overlaps the two posts that carry the rails to the floor (0.3 m before the
first bar, just outside the bar ends): at level 1 a fifth of the jump-up starts
have the robot inside a post, up to 8 cm deep (27 of 128 envs), so those
episodes would begin with MuJoCo pushing the robot out of a solid. Such a start
is moved sideways, between the posts, until every robot geom beside a post
clears it by ``margin``; where the robot is wider than the gap (a wide stance on
a 0.7 m ladder), it moves along x to the nearer side of the posts instead. Every
other start keeps its draw. The rails above are out of reach: the standing robot
is 1.39 m tall, the lowest rail 1.57 m (first bar at 1.6 m, 5° tilt).
"""

from __future__ import annotations

import torch


def clear_of_posts(xy: torch.Tensor, posts: torch.Tensor, post_half: float,
                   boxes: torch.Tensor, margin: float) -> torch.Tensor:
    """Base positions ``xy`` (n, 2) moved so every geom box (n, G, 4) (relative to the
    base: ``core.env.standing_start.StandingStartProbe.planar_boxes``) clears the two
    start posts ``posts`` (n, 2, 2) (left, right; square, half side ``post_half``, one
    x) by ``margin``: in y to between the posts, or, where no y fits, in x to the
    nearer side of them. Returns a new tensor."""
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
