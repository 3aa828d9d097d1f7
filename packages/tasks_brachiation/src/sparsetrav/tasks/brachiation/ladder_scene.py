"""A task's ladder: the terrain pool, its per-variant tensors, and per-env views of them.

Every ladder task builds the robot's ``standing`` scene (floor + robot) and adds
a :class:`~sparsetrav.core.env.terrain_pool.TerrainPool` of ``K`` ladder variants
spread evenly over ``L`` curriculum levels ``linspace(0, 1, L)`` (``K / L`` per
level). At reset each env gets a random variant of the level nearest its own.
The pool's default (``K`` distinct levels) would give all envs at one level
the *same* ladder, so the levels are grouped here. Bars are padded to
:data:`MAX_BARS` slots so the privileged observation has a fixed size.
"""

from __future__ import annotations

import numpy as np
import torch

from sparsetrav.core.env.proprio import quat_yaw as yaw
from sparsetrav.core.env.proprio import to_yaw_frame
from sparsetrav.core.env.terrain_pool import TerrainPool
from sparsetrav.core.sim.mirror import ColumnMirror
from sparsetrav.tasks.brachiation.terrain.ladder import LadderConfig, LadderTerrain

MAX_BARS = 8
# One bar slot (e0, e1, radius, valid): endpoints trade places, their y negated.
BAR_MIRROR = ColumnMirror(negate=(1, 4), swap=((0, 3), (1, 4), (2, 5)), width=8)
"""Bar slots of the privileged observation (the paper's ladders have 6-8 bars)."""


class LadderScene:
    """K ladder variants and the variant of each env.

    Per-variant attributes (K leading), world frame, m / rad:
        endpoints (K, MAX_BARS, 2, 3), valid (K, MAX_BARS) bool, radii (K, MAX_BARS),
        centres (K, MAX_BARS, 3), num_bars (K,) long, height, spacing, width, tilt (K,),
        corridor (K, 4) as (x_min, x_max, y_min, y_max), start_posts (K, 2, 2) the
        planar centres of the left and right posts before the first bar.
    """

    def __init__(self, config: LadderConfig, num_variants: int, rng: np.random.Generator,
                 num_levels: int = 4) -> None:
        if num_levels < 1:
            raise ValueError(f"terrain_levels={num_levels}: need at least one curriculum level")
        if config.num_bars[1] > MAX_BARS:
            raise ValueError(f"LadderConfig.num_bars={config.num_bars}: at most {MAX_BARS} bars "
                             "fit the privileged bar observation")
        distinct = np.linspace(0.0, 1.0, min(num_levels, num_variants))
        levels = np.sort(distinct[np.arange(num_variants) % len(distinct)])
        self.pool = TerrainPool(LadderTerrain(config), num_variants, rng, levels=levels)
        infos = self.pool.infos
        k = len(infos)
        self.endpoints = torch.zeros(k, MAX_BARS, 2, 3, dtype=torch.float64)
        self.radii = torch.zeros(k, MAX_BARS, dtype=torch.float64)
        self.valid = torch.zeros(k, MAX_BARS, dtype=torch.bool)
        for i, info in enumerate(infos):
            n = info.num_bars
            self.endpoints[i, :n] = torch.from_numpy(np.array(info.bar_endpoints))
            self.radii[i, :n] = torch.from_numpy(np.array(info.radii))
            self.valid[i, :n] = True
        self.centres = self.endpoints.mean(dim=2)
        self.num_bars = self.valid.sum(dim=1)
        self.height = torch.tensor([i.height for i in infos], dtype=torch.float64)
        self.spacing = torch.tensor([i.spacing for i in infos], dtype=torch.float64)
        self.width = torch.tensor([i.width for i in infos], dtype=torch.float64)
        self.tilt = torch.tensor([i.tilt for i in infos], dtype=torch.float64)
        self.corridor = torch.tensor([i.corridor for i in infos], dtype=torch.float64)
        self.levels = torch.as_tensor(self.pool.levels, dtype=torch.float64)
        # The two posts at the start end (left, right): (K, 2, 2) planar centres, and
        # their half side; the terrain puts them ``support_margin`` before the first bar
        # along the ladder axis, just outside the bar ends (LadderTerrain._add_supports).
        axis_x = torch.cos(self.tilt)
        half = 0.5 * self.width + config.rail_half_size
        x = self.centres[:, 0, 0] - config.support_margin * axis_x
        self.start_posts = torch.stack([torch.stack([x, self.centres[:, 0, 1] + half], -1),
                                        torch.stack([x, self.centres[:, 0, 1] - half], -1)], 1)
        self.post_half_size = config.rail_half_size

    @property
    def num_variants(self) -> int:
        return self.pool.num_variants

    # -- construction ------------------------------------------------------------
    def build_scene(self, env):
        """The robot's standing scene with every ladder slot added (an uncompiled spec)."""
        spec = env.robot.build_scene("standing")
        self.pool.add_to(spec)
        return spec

    def bind(self, env) -> None:
        self.pool.bind(env.backend, env.model.geom_pos, env.model.geom_quat)

    # -- per env -------------------------------------------------------------------
    def assign(self, env, env_ids: torch.Tensor, variants: torch.Tensor | None = None) -> None:
        """Give ``env_ids`` a variant near their curriculum level (or ``variants``)."""
        if variants is None:
            variants = self.pool.variants_for_levels(env.curriculum.levels[env_ids], env.gen)
        self.pool.assign(env.backend, env_ids, variants)

    @property
    def variant(self) -> torch.Tensor:
        """(N,) long, each env's variant."""
        return self.pool.variant_of_env

    def of_env(self, name: str) -> torch.Tensor:
        """A per-variant attribute (e.g. ``"endpoints"``) indexed by each env's variant."""
        return getattr(self, name)[self.variant]

    def bar_observation(self, env) -> torch.Tensor:
        """(N, MAX_BARS * 8) privileged bars: both endpoints relative to the base in its yaw
        frame (6), radius (1), slot holds a bar (1); empty slots are zero."""
        heading = yaw(env.base_quat)
        rel = self.of_env("endpoints") - env.base_pos[:, None, None, :]
        rel = to_yaw_frame(rel.reshape(env.num_envs, -1, 3), heading)
        valid = self.of_env("valid")
        rel = rel.reshape(env.num_envs, MAX_BARS, 6) * valid[..., None]
        return torch.cat([rel, self.of_env("radii")[..., None], valid[..., None].double()],
                         dim=-1).reshape(env.num_envs, -1)


def mirror_bar_observation(x: torch.Tensor) -> torch.Tensor:
    """(n, MAX_BARS * 8) :meth:`LadderScene.bar_observation` of the mirrored state (y -> -y).

    Each bar's endpoints are mirrored and swapped: the ladder builds endpoint 0 at the
    bar's -y end, so the mirrored bar's endpoint 0 is the mirror of endpoint 1.
    """
    return BAR_MIRROR(x.reshape(x.shape[0], MAX_BARS, 8)).reshape(x.shape)
