"""Per-env procedural terrain on a batch that must share one model layout.

``mujoco.batch`` simulates copies of one model, so every env has the same
geoms. A :class:`TerrainPool` builds ``K`` variants of a terrain (each sampled
at a curriculum level), merges their geoms into *slots* of the one scene, and
gives each env a variant by writing the slots' per-env pose and size
(:meth:`SimBackend.set_geoms`). A slot a variant does not use is *parked*: moved
100 m below the floor (world geoms never collide with each other, and the floor
hides it from rays) and put in :data:`PARKED_GROUP`, which the lidar does not
cast against.

Primitive geoms share a slot by name across variants (their size may differ);
mesh geoms get one slot per variant, because a mesh's shape is part of the
model and cannot vary per env.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np
import torch

from sparsetrav.core.progress import progress as progress_bar
from sparsetrav.core.scene import SceneBuilder
from sparsetrav.core.sim.backend import SimBackend

PARKED_GROUP = 5
PARK_DEPTH = 100.0  # [m] below the floor


@dataclass(frozen=True)
class _GeomRecord:
    type: int
    pos: np.ndarray  # (3,)
    quat: np.ndarray  # (4,)
    size: np.ndarray  # (3,)
    rgba: np.ndarray
    friction: np.ndarray
    mesh: tuple[np.ndarray, np.ndarray] | None  # (vertices (V*3,), faces (F*3,))


def _records(spec: mujoco.MjSpec) -> dict[str, _GeomRecord]:
    meshes = {m.name: (np.array(m.uservert), np.array(m.userface)) for m in spec.meshes}
    out = {}
    for g in spec.geoms:
        if not g.name:
            raise ValueError("terrain geoms must be named (the pool matches them by name)")
        out[g.name] = _GeomRecord(int(g.type), np.array(g.pos), np.array(g.quat),
                                  np.array(g.size), np.array(g.rgba), np.array(g.friction),
                                  meshes.get(g.meshname) if g.type == mujoco.mjtGeom.mjGEOM_MESH
                                  else None)
    return out


DEFAULT_LEVEL_COUNT = 8


def default_levels(num_variants: int, num_levels: int = DEFAULT_LEVEL_COUNT) -> np.ndarray:
    """(K,) levels: ``num_levels`` evenly spaced levels, several variants each.

    Several variants per level matter: with one each, every env at a level
    would get the same terrain.
    """
    count = min(num_levels, num_variants)
    distinct = np.linspace(0.0, 1.0, count) if count > 1 else np.ones(1)
    return np.sort(np.resize(distinct, num_variants))


class TerrainPool:
    """``K`` variants of one terrain, merged into a scene as geom slots.

    Attributes:
        infos: what ``terrain.build`` returned for each variant (K,).
        levels: (K,) curriculum level each variant was sampled at.
        slot_names: (S,) geom names in the compiled scene.
        variant_of_env: (N,) long, the variant each env currently has (after bind).
    """

    def __init__(self, terrain, num_variants: int, rng: np.random.Generator,
                 levels: np.ndarray | None = None, progress: bool = False) -> None:
        if num_variants < 1:
            raise ValueError(f"num_variants={num_variants}: need at least one terrain variant")
        self.levels = (default_levels(num_variants) if levels is None
                       else np.asarray(levels, dtype=float))
        if self.levels.shape != (num_variants,):
            raise ValueError(f"levels: need {num_variants} values, got {self.levels.shape}")
        takes_level = "level" in inspect.signature(terrain.build).parameters
        self.infos, variants = [], []
        for level in progress_bar(self.levels, desc="terrain variants", disable=not progress,
                                  leave=False):
            scene = SceneBuilder()
            kwargs = {"level": float(level)} if takes_level else {}
            self.infos.append(terrain.build(scene, rng, **kwargs))
            variants.append(_records(scene.spec))
        self._variants = variants
        self._slots = self._merge(variants)
        self.slot_names = tuple(self._slots)
        self.variant_of_env: torch.Tensor | None = None

    @property
    def num_variants(self) -> int:
        return len(self.infos)

    @staticmethod
    def _merge(variants: list[dict[str, _GeomRecord]]) -> dict[str, tuple[int, str]]:
        """slot name -> (first variant that has it, geom name in that variant)."""
        slots: dict[str, tuple[int, str]] = {}
        types: dict[str, int] = {}
        for k, records in enumerate(variants):
            for name, rec in records.items():
                if rec.mesh is not None:
                    slots[f"{name}@{k}"] = (k, name)
                    continue
                if name in types and types[name] != rec.type:
                    raise ValueError(f"terrain geom {name!r} changes type between variants; "
                                     "give geoms of different shapes different names")
                types[name] = rec.type
                slots.setdefault(name, (k, name))
        return slots

    def add_to(self, spec: mujoco.MjSpec) -> None:
        """Add every slot to ``spec`` (the robot scene), posed as its first variant."""
        for slot, (k, name) in self._slots.items():
            rec = self._variants[k][name]
            geom = spec.worldbody.add_geom(name=slot, type=rec.type, pos=rec.pos, quat=rec.quat,
                                           size=rec.size, rgba=rec.rgba, friction=rec.friction)
            if rec.mesh is not None:
                mesh = spec.add_mesh(name=slot)
                mesh.uservert, mesh.userface = rec.mesh[0].tolist(), rec.mesh[1].tolist()
                mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL
                geom.meshname = slot

    def bind(self, backend: SimBackend, compiled_pos: np.ndarray,
             compiled_quat: np.ndarray) -> None:
        """Precompute per-variant slot poses, given the compiled model's geom poses.

        ``compiled_pos``/``compiled_quat``: (ngeom, 3/4) from the compiled model
        (meshes are re-centred by the compiler, so their pose is read back, not
        recomputed).
        """
        layout = backend.layout
        self.geom_ids = torch.as_tensor([layout.geom(s) for s in self.slot_names])
        k_count, s_count = self.num_variants, len(self.slot_names)
        pos = np.zeros((k_count, s_count, 3))
        quat = np.zeros((k_count, s_count, 4))
        size = np.zeros((k_count, s_count, 3))
        active = np.zeros((k_count, s_count), dtype=bool)
        for s, slot in enumerate(self.slot_names):
            first_k, name = self._slots[slot]
            gid = int(self.geom_ids[s])
            base = self._variants[first_k][name]
            for k in range(k_count):
                rec = self._variants[k].get(name)
                is_mesh_slot = base.mesh is not None
                used = (k == first_k) if is_mesh_slot else rec is not None
                active[k, s] = used
                if is_mesh_slot or rec is None:
                    pos[k, s], quat[k, s], size[k, s] = (compiled_pos[gid], compiled_quat[gid],
                                                         base.size)
                else:
                    pos[k, s], quat[k, s], size[k, s] = rec.pos, rec.quat, rec.size
                if not used:
                    pos[k, s, 2] -= PARK_DEPTH
        # On the backend's device: they are indexed by env-side (device) variant ids.
        pos, quat, size, active = (torch.as_tensor(a, device=backend.device)
                                   for a in (pos, quat, size, active))
        self._pos, self._quat, self._size, self._active = pos, quat, size, active
        self.variant_of_env = torch.zeros(backend.num_envs, dtype=torch.long,
                                          device=backend.device)

    def assign(self, backend: SimBackend, env_ids: torch.Tensor, variants: torch.Tensor) -> None:
        """Give env ``env_ids[i]`` terrain variant ``variants[i]``."""
        if self.variant_of_env is None:
            raise RuntimeError("TerrainPool.bind must run before assign")
        env_ids = torch.as_tensor(env_ids, dtype=torch.long)
        variants = torch.as_tensor(variants, dtype=torch.long)
        backend.set_geoms(env_ids, self.geom_ids, pos=self._pos[variants],
                          quat=self._quat[variants], size=self._size[variants])
        group = backend.model_field("geom_group")
        rows = group[env_ids]
        rows[:, self.geom_ids] = torch.where(self._active[variants], 0, PARKED_GROUP).to(rows.dtype)
        group[env_ids] = rows
        self.variant_of_env[env_ids] = variants

    def variants_for_levels(self, levels: torch.Tensor, generator: torch.Generator | None = None
                            ) -> torch.Tensor:
        """For each env level, a random variant among those sampled at the nearest level."""
        pool_levels = torch.as_tensor(self.levels)
        distinct = torch.unique(pool_levels)
        nearest = distinct[torch.argmin((levels[:, None] - distinct[None, :]).abs(), dim=1)]
        candidates = (pool_levels[None, :] == nearest[:, None]).double()
        return torch.multinomial(candidates, 1, generator=generator).squeeze(1)


def stack_info(infos: list, getter: Callable[[object], np.ndarray]) -> torch.Tensor:
    """(K, ...) tensor of one per-variant quantity, e.g. bar endpoints."""
    return torch.as_tensor(np.stack([getter(i) for i in infos]))
