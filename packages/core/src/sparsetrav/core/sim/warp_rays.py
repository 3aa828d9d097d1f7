"""Ray casting of the MuJoCo Warp backend (a mixin of :class:`.WarpBackend`).

``mujoco_warp.rays`` casts the same number of rays in every world; a cast for a
subset of envs fills the other worlds' rows with a harmless ray and drops them.
``geom_group`` is shared across worlds in mujoco_warp, so a per-env group (the
terrain pool parks unused geoms in another group) is applied by hiding, for one
cast, each world's geoms outside the requested groups (per-world
``geom_matid = -1`` and alpha 0, which the ray kernel skips).
"""

from __future__ import annotations

from collections.abc import Sequence

import torch

from sparsetrav.core.sim.backend import EnvIds
from sparsetrav.core.sim.warp_fields import RAY_MASK_FIELDS


class WarpRays:
    """``ray`` for :class:`.WarpBackend` (uses its device, fields, mask and push helpers)."""

    def _buffers(self, nray: int) -> tuple:
        if nray not in self._ray_buffers:
            wp, n, dev = self._wp, self.num_envs, self._dev
            pnt = torch.zeros(n, nray, 3, dtype=torch.float32, device=self.device)
            vec = torch.zeros_like(pnt)
            vec[..., 2] = -1.0  # worlds not asked for cast a harmless ray
            self._ray_buffers[nray] = (
                pnt, vec, wp.from_torch(pnt, dtype=wp.vec3), wp.from_torch(vec, dtype=wp.vec3),
                wp.empty(nray, dtype=int, device=dev), wp.empty((n, nray), dtype=float, device=dev),
                wp.empty((n, nray), dtype=int, device=dev),
                wp.empty((n, nray), dtype=wp.vec3, device=dev))
        return self._ray_buffers[nray]

    def ray(self, origins: torch.Tensor, directions: torch.Tensor,
            geomgroup: Sequence[int] | None = None, include_static: bool = True,
            exclude_body: int = -1, env_ids: EnvIds = None) -> tuple[torch.Tensor, torch.Tensor]:
        mask = self._mask(env_ids)
        rows = slice(None) if mask is None else torch.from_numpy(mask).to(self.device)
        nray = directions.shape[1]
        pnt, vec, wpnt, wvec, exclude, dist, geomid, normal = self._buffers(nray)
        pnt[rows] = origins.to(self.device, torch.float32).expand(-1, nray, -1)
        vec[rows] = directions.to(self.device, torch.float32)
        exclude.fill_(int(exclude_body))
        group = self._ray_groups(geomgroup)
        self._push()
        with self._scope():
            if self._kinematics_stale:
                # Rays read geom poses; after a step without refresh they are one
                # substep old, while the CPU backend's rays use the current qpos.
                self._mjw.kinematics(self._m, self._d)
                self._kinematics_stale = False
            restore = self._hide_geoms(geomgroup)
            try:
                self._mjw.rays(self._m, self._d, wpnt, wvec, group, bool(include_static),
                               exclude, dist, geomid, normal)
            finally:
                if restore is not None:
                    restore()
        d, g = self._view(dist), self._view(geomid)
        return d[rows].double(), g[rows].clone()

    def _ray_groups(self, geomgroup: Sequence[int] | None):
        vec6 = self._mjw._src.types.vec6
        if geomgroup is None or "geom_group" in self._fields:
            return vec6(-1.0, -1.0, -1.0, -1.0, -1.0, -1.0)  # no group filter in the kernel
        flags = [float(bool(v)) for v in geomgroup]
        if len(flags) != 6:
            raise ValueError(f"geomgroup={list(geomgroup)}: need six 0/1 flags")
        return vec6(*flags)

    def _hide_geoms(self, geomgroup: Sequence[int] | None):
        """With a per-env ``geom_group``, hide each world's geoms outside ``geomgroup``
        for one ray cast; returns the function that puts their visibility back."""
        if geomgroup is None or "geom_group" not in self._fields:
            return None
        allowed = torch.tensor([bool(v) for v in geomgroup], device=self.device)
        hidden = ~allowed[self._fields["geom_group"][1].clamp(0, 5).long()]
        for name in RAY_MASK_FIELDS:
            self.model_field(name)
        # The raw arrays, written directly: the mirrors stay as callers left them.
        rgba, matid = (self._fields[name][0] for name in RAY_MASK_FIELDS)
        alpha, mats = rgba[..., 3].clone(), matid.clone()
        rgba[..., 3] = torch.where(hidden, torch.zeros_like(alpha), alpha)
        matid.copy_(torch.where(hidden, torch.full_like(mats, -1), mats))

        def restore() -> None:
            rgba[..., 3] = alpha
            matid.copy_(mats)
        return restore
