"""The ducking teacher's height map: a ground channel and an upward-cast overhead channel.

The paper's ducking teacher "follows the training formulation of AME-2 with an
additional upward-directed raycast channel on its height map to register
overhead obstacles"; the map is privileged (teacher and critic), never seen by
the student. AME-2's own map layout was not available to us, so this is our
layout (docs: "Ducking height map" in the report of this package):

Grid
    A robot-centric grid of ``nx × ny`` sample points, yaw-aligned with the
    base (x along the base heading, y to its left; roll and pitch ignored so
    the map stays level when the robot leans to duck). Points are
    ``resolution`` apart and span ``length × width`` between the outermost
    points, centred ``forward_offset`` ahead of the base. Defaults: 1.6 m ×
    1.0 m at 0.1 m, centre 0.2 m ahead, so x ∈ [−0.6, 1.0] m, y ∈ [−0.5,
    0.5] m: 17 × 11 points. Point ``(ix, iy)`` sits at base-frame
    ``(x0 + ix·res, y0 + iy·res)`` (ix forward, iy leftward).
Channel 0, ground [m, world z; every sparsetrav scene has its floor at z = 0]
    A ray cast *down* from world height ``split_height`` at the point: the
    height of the first world surface below the split (floor, box top). Cells
    with nothing below read ``min_height``. Surfaces above the split are not
    ground: they belong to channel 1.
Channel 1, overhead clearance [m]
    A ray cast *up* from just above that ground surface: the free vertical
    space between the ground and the lowest world surface above it (a bar's
    underside), clipped to ``[0, max_clearance]``. A point with nothing above
    reads ``max_clearance`` (the "none" value :attr:`HeightMap.none`), so the
    channel is continuous: higher means more room.

Only world geoms (group 0) are cast against: the robot (group 3), its visuals
and parked terrain-pool slots (group 5) are ignored. Known limitation: a solid
that reaches through the split height (a bar's post) is a column the downward
ray enters from inside; MuJoCo's ray skips a box it starts in, so the post's
cells read floor (0) with a clearance up to the post's top.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

from sparsetrav.core.env.proprio import quat_yaw

WORLD_GROUP = (1, 0, 0, 0, 0, 0)  # geom groups the rays see: world geoms only
_LIFT = 1e-3  # [m] the upward ray starts this far above the ground hit (not on the surface)


@dataclass(frozen=True)
class HeightMapConfig:
    """Lengths in m, world z for heights."""

    length: float = 1.6
    """Extent along the base heading between the first and last points [m]."""
    width: float = 1.0
    """Extent across the heading [m]."""
    resolution: float = 0.1
    """Point spacing [m]."""
    forward_offset: float = 0.2
    """Grid centre ahead of the base, along the heading [m] (the robot walks forward)."""
    split_height: float = 1.0
    """World z [m] separating ground (below) from overhead obstacles (above); keep it
    below the lowest obstacle clearance and above any steppable terrain."""
    min_height: float = -1.0
    """Ground value where the downward ray finds nothing [m]."""
    max_clearance: float = 2.0
    """Clearance value where the upward ray finds nothing, and the clip [m]."""

    def __post_init__(self) -> None:
        if self.resolution <= 0:
            raise ValueError(f"HeightMapConfig.resolution={self.resolution!r}: must be > 0 [m]")
        for name in ("length", "width"):
            value = getattr(self, name)
            steps = value / self.resolution
            if value < 0 or abs(steps - round(steps)) > 1e-6:
                raise ValueError(f"HeightMapConfig.{name}={value!r}: must be >= 0 and a whole "
                                 f"number of resolution={self.resolution!r} steps")
        if self.min_height >= self.split_height:
            raise ValueError(f"HeightMapConfig.min_height={self.min_height!r} must be below "
                             f"split_height={self.split_height!r}")
        if self.max_clearance <= 0:
            raise ValueError(f"HeightMapConfig.max_clearance={self.max_clearance!r}: must be "
                             "> 0 [m]")

    @property
    def shape(self) -> tuple[int, int]:
        """(nx, ny) sample points."""
        return (round(self.length / self.resolution) + 1,
                round(self.width / self.resolution) + 1)


base_yaw = quat_yaw  # (N,) heading [rad] of (N, 4) unit quaternions (w, x, y, z)


class HeightMap:
    """Batched two-channel height map around each env's base.

    Attributes:
        offsets: (P, 2) point offsets in the base yaw frame [m], P = nx·ny, x-major
            (point ``ix·ny + iy``).
        shape: (2, nx, ny) of one env's map.
    """

    CHANNELS = ("ground", "clearance")

    def __init__(self, config: HeightMapConfig | None = None) -> None:
        self.config = config or HeightMapConfig()
        c = self.config
        nx, ny = c.shape
        xs = c.forward_offset - 0.5 * c.length + c.resolution * torch.arange(nx,
                                                                              dtype=torch.float64)
        ys = -0.5 * c.width + c.resolution * torch.arange(ny, dtype=torch.float64)
        gx, gy = torch.meshgrid(xs, ys, indexing="ij")
        self.offsets = torch.stack([gx.reshape(-1), gy.reshape(-1)], dim=1)
        self.shape = (2, nx, ny)

    @property
    def none(self) -> float:
        """Clearance value of a point with no overhead obstacle [m]."""
        return self.config.max_clearance

    @property
    def size(self) -> int:
        """Values per env in :meth:`flat`."""
        return math.prod(self.shape)

    def points(self, base_pos: torch.Tensor, yaw: torch.Tensor) -> torch.Tensor:
        """(N, P, 2) world xy [m] of the sample points, given (N, 3) base positions and (N,)
        headings [rad]."""
        cos, sin = torch.cos(yaw)[:, None], torch.sin(yaw)[:, None]
        ox, oy = self.offsets[None, :, 0], self.offsets[None, :, 1]
        x = base_pos[:, None, 0] + cos * ox - sin * oy
        y = base_pos[:, None, 1] + sin * ox + cos * oy
        return torch.stack([x, y], dim=-1)

    def compute(self, backend, base_pos: torch.Tensor, yaw: torch.Tensor,
                env_ids: torch.Tensor | None = None) -> torch.Tensor:
        """(n, 2, nx, ny) map [m]: channel 0 ground height, channel 1 overhead clearance.

        ``base_pos`` (n, 3) and ``yaw`` (n,) of the n envs in ``env_ids`` (all if None).
        Two ray casts per point, all envs in one batched call each.
        """
        c = self.config
        xy = self.points(base_pos.to(torch.float64), yaw.to(torch.float64))
        n, p = xy.shape[:2]
        down = torch.zeros(n, p, 3, dtype=torch.float64)
        down[..., 2] = -1.0
        origins = torch.cat([xy, torch.full((n, p, 1), c.split_height, dtype=torch.float64)], -1)
        dist, _ = backend.ray(origins, down, geomgroup=WORLD_GROUP, env_ids=env_ids)
        ground = torch.where(dist >= 0, c.split_height - dist,
                             torch.full_like(dist, c.min_height)).clamp(min=c.min_height)

        up_origins = torch.cat([xy, (ground + _LIFT)[..., None]], dim=-1)
        dist_up, _ = backend.ray(up_origins, -down, geomgroup=WORLD_GROUP, env_ids=env_ids)
        clearance = torch.where(dist_up >= 0, dist_up + _LIFT,
                                torch.full_like(dist_up, c.max_clearance))
        clearance = clearance.clamp(0.0, c.max_clearance)
        return torch.stack([ground, clearance], dim=1).reshape(n, *self.shape)

    def mirror_flat(self, x: torch.Tensor) -> torch.Tensor:
        """(n, 2·nx·ny) :meth:`flat` maps of the mirrored state (y -> -y): the grid's y
        points are symmetric about the heading, so point ``iy`` trades with ``ny - 1 - iy``."""
        return x.reshape(x.shape[0], *self.shape).flip(-1).reshape(x.shape)

    def flat(self, backend, base_pos: torch.Tensor, yaw: torch.Tensor) -> torch.Tensor:
        """(N, 2·nx·ny) the map of every env, flattened channel-major (ground first)."""
        return self.compute(backend, base_pos, yaw).reshape(base_pos.shape[0], -1)
